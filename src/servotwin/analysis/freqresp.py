"""Frequency response: Bode curves of the mass-spring-damper, of the linearised full
model and of the nonlinear full model measured with stepped sines at several amplitudes,
with the bandwidths at -3 dB and at -90 degrees of each.

Every curve is the response of the position (XJ, or x) to the position command ComC
[m/m]. A measured point is one simulation of ComC = A·sin(ωt) from rest: after the
transient has died out, the fundamental a·sin ωt + b·cos ωt + c is fitted by least squares
over whole periods, and the response is (a + jb)/A (stepped sines rather than one
sweep: each point is then a steady state). Saturations and friction make it depend on
A: once the EHSA's spool saturates its surface rate is held at vmax = GQ·XSM/AJ (the
EMA's at its no-load speed at VSAT, equivalence.rate_limit), so a sine of amplitude A is
rate-limited where A·ω·|G(jω)| > vmax, and its fundamental is at most (4/π)·vmax/ω.

Sized to the actuator (DESIGN §7.4): the default amplitudes come from the rate limit and
the stroke (none rests on a stop); a measured point that reaches a limit (current,
spool, pressure, voltage, end stop) is flagged with its name; the frequency grid is
refined around every lightly damped pole pair of the linearised model (the oil column,
a second-order valve, a transmission), so a resonance's peak and its 180-degree phase
swing are resolved; every phase is unwrapped, a measured curve's along the linearised
one (the branch that follows its change between neighbouring points). A large sine's
resonance is not the linearised one: with the current saturated and PJ held within
±PSR, the oil column of a compressible set is a saturating spring, and the phase of a
curve driven that hard swings below the linearised resonance, outside the points
refined for it. So a measured curve is refined on itself too: between two neighbours
whose phases differ by more than STEP_DEG a point is measured at their geometric mean,
until none do (or REFINE_ROUNDS halvings: a true jump, as of a jump resonance, stays).
"""

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq

from ..equivalence.derive import equivalent, rate_limit
from ..errors import ParameterError, ResultError, SignalError
from ..models import signals
from ..params import MSD
from ..simulation.simulate import simulate
from . import linear

# Default sine amplitudes as multiples of the amplitude whose linear response needs the
# model's rate limit at its -3 dB bandwidth: well inside, at and beyond the limit.
DEFAULT_SHARES = (0.01, 1.0, 3.0)
SETTLE = 10.0  # transient time in slowest time constants of the linearised model
# ... and at least this many periods: once rate-limited, the surface's offset from the
# sine decays only while it is off its limit, much slower than the linear modes (at 6x
# the rate-limited amplitude, 1 period left the fundamental 0.5 % high, 6 periods 0.01 %)
SETTLE_PERIODS = 6
PERIODS = 3  # whole periods the fundamental is fitted over
POINTS = 200  # frequencies of a linear curve
MEASURED_POINTS = 16  # frequencies of a measured curve, besides those at resonances
LIGHT = 0.3  # pole pairs damped less than this are resolved by extra points
# Around a resonance of damping ratio z at wr: RES_POINTS linear-curve points (and
# RES_MEASURED measured ones) over wr·(1 ± RES_SPAN·z), spaced finer than the z·wr over
# which the phase swings by 90 degrees.
RES_SPAN, RES_POINTS, RES_MEASURED = 6.0, 61, 13
# A measured curve's phase may change by at most this much between neighbours [deg]:
# the unwrapping along the guide is then far from the 180 degrees where it would be
# ambiguous, and the bandwidths' interpolation runs on a resolved phase.
STEP_DEG = 45.0
REFINE_ROUNDS = 6  # halvings of a steep interval at most (a 1.34 step to 1.005)
# ... and at most this many added points per point of the given grid, the steepest
# intervals first: a curve whose phase never settles (a limit cycle's, say) would
# otherwise double its points every round
REFINE_SHARE = 1.0
STROKE_SHARE = 0.8  # the largest default amplitude keeps the peak position within this share of XJM
HALF_POWER_DB = -10.0 * math.log10(2.0)  # "-3 dB"


@dataclass(frozen=True, eq=False)
class Curve:
    """One Bode curve. w [rad/s]; h the complex response position/command [m/m];
    reference the gain the -3 dB bandwidth is measured from (the static gain of a
    linear curve, the lowest-frequency gain of a measured one); amplitude [m] of the
    command for a measured curve (NaN for a linear one); exact, for a linear curve, the
    response as a function of w, which the bandwidths are refined on."""

    label: str
    w: np.ndarray
    h: np.ndarray
    reference: float
    amplitude: float = math.nan
    exact: object = None
    guide: object = None  # the linearised curve's unwrapped phase [deg] at w
    at_limit: tuple = ()  # per point, the limits the measuring run reached

    @property
    def mag_db(self):
        return 20.0 * np.log10(np.abs(self.h))

    @property
    def phase_deg(self):
        if self.guide is None:
            return np.degrees(np.unwrap(np.angle(self.h)))
        return unwrap_along(np.degrees(np.angle(self.h)), self.guide)

    @property
    def limits_reached(self):
        """The limits any measuring run of the curve reached, in the kernel's order."""
        return sorted({name for names in self.at_limit for name in names})

    def peak(self, w0, z):
        """The frequency [rad/s] of the gain's local maximum nearest a resonance at w0
        of damping ratio z, NaN when the gain has none there: refined on the exact
        response of a linear curve, by a parabola in log w through the three highest
        samples of a measured one."""
        span = max(RES_SPAN * z, 0.02)
        near = np.flatnonzero(np.abs(self.w / w0 - 1.0) <= span)
        if near.size < 3:
            return math.nan
        g = self.mag_db[near]
        k = int(np.argmax(g))
        if k in (0, near.size - 1):
            return math.nan  # the gain rises to the window's edge: no peak here
        j = near[k]
        if self.exact is not None:
            from scipy.optimize import minimize_scalar

            f = lambda x: -abs(self.exact(math.exp(x)))
            res = minimize_scalar(f, bounds=(math.log(self.w[j - 1]), math.log(self.w[j + 1])),
                                  method="bounded", options={"xatol": 1e-9})
            return float(math.exp(res.x))
        x, y = np.log(self.w[j - 1:j + 2]), self.mag_db[j - 1:j + 2]
        a, b, _ = np.polyfit(x, y, 2)
        return float(math.exp(-b / (2 * a))) if a < 0 else float(self.w[j])

    @property
    def bandwidth_3db(self):
        """The first frequency [rad/s] where the gain falls to `reference`/sqrt(2)
        (half power, -3.01 dB)."""
        def gain(h, _):
            return 20.0 * np.log10(np.abs(h) / self.reference)
        return self._crossing(gain(self.h, None), HALF_POWER_DB, gain, "dB")

    @property
    def bandwidth_90(self):
        """The first frequency [rad/s] where the phase lag reaches 90 degrees."""
        def phase(h, k):  # unwrapped about the sample k of the curve
            return self.phase_deg[k] + np.degrees(np.angle(h / self.h[k]))
        return self._crossing(self.phase_deg, -90.0, phase, "deg")

    def _crossing(self, y, level, of, unit):
        """The first crossing of `level`: bracketed on the samples, then solved on the
        exact response of a linear curve, or on a monotone cubic through the measured
        points (in log w) of a measured one."""
        w = crossing(self.w, y, level)
        k = int(np.searchsorted(self.w, w))
        if math.isnan(w) or k == 0:
            return w
        lo, hi = self.w[k - 1], self.w[k]
        if self.exact is not None:
            f = lambda x: of(self.exact(x), k - 1) - level
        else:
            spline = PchipInterpolator(np.log(self.w), y)
            f = lambda x: float(spline(math.log(x))) - level
        f_lo, f_hi = f(lo), f(hi)
        if not f_lo * f_hi < 0.0:
            # The samples cross the level by a rounding only (a phase flat at -90 deg
            # to 1e-14 over decades, as without a position loop): no frequency is it.
            raise ResultError(f"the response stays within rounding of {level:g} {unit} from "
                              f"{lo:.4g} to {hi:.4g} rad/s: where it crosses is not "
                              "resolved; look at the loop gains (Krel, Kass)")
        return float(brentq(f, lo, hi, xtol=1e-12 * hi))


def unwrap_along(phase, guide):
    """`phase` [deg] (each in (-180, 180]) on the 360-degree branches that follow
    `guide` [deg], an unwrapped phase at the same points: the first point takes the
    branch nearest the guide, each next one the branch nearest the previous point plus
    the guide's change between the two (a resonance may swing 180 degrees between two
    measured points; the guide says which way)."""
    phase, guide = np.asarray(phase, float), np.asarray(guide, float)
    out = np.empty_like(phase)
    expected = guide[0]
    for k in range(len(phase)):  # one per measured point (tens), not per time step
        if k:
            expected = out[k - 1] + guide[k] - guide[k - 1]
        out[k] = phase[k] + 360.0 * np.round((expected - phase[k]) / 360.0)
    return out


def resonances(p):
    """[(wr [rad/s], z [-])]: the lightly damped (z < LIGHT) pole pairs of `p`
    linearised about rest, slowest first."""
    poles = np.linalg.eigvals(_system(p).A)
    pairs = poles[poles.imag > 0]
    out = [(float(abs(q)), float(-q.real / abs(q))) for q in pairs]
    return sorted((wr, z) for wr, z in out if z < LIGHT)


def refined(w, p, points=RES_POINTS):
    """The grid `w` with `points` more around each resonance of `p` inside it."""
    extra = [wr * (1.0 + np.linspace(-1.0, 1.0, points) * min(RES_SPAN * z, 0.5))
             for wr, z in resonances(p) if w[0] < wr < w[-1]]
    return np.unique(np.concatenate([np.asarray(w, float), *extra])) if extra else w


def crossing(w, y, level):
    """The first w where y falls to `level`, interpolated in log w; NaN if it never does."""
    below = np.flatnonzero(y <= level)
    if below.size == 0:
        return math.nan
    k = below[0]
    if k == 0:
        return math.nan  # below the level from the first sample: not bracketed
    frac = (y[k - 1] - level) / (y[k - 1] - y[k])
    return float(np.exp(np.log(w[k - 1]) + frac * (np.log(w[k]) - np.log(w[k - 1]))))


def default_band(p):
    """Frequencies [rad/s] from wn/50 (or a tenth of the slow pole, for a heavily damped
    loop whose -3 dB point lies far below wn) to 5·wn of the equivalent, or to twice the
    fastest lightly damped resonance of the full model when that lies beyond."""
    eq = equivalent(p)
    m = eq.msd
    slow = float(np.min(np.abs(np.roots([m.M, m.Cass + m.Crel, m.Kass + m.Krel]))))
    top = max([5.0 * eq.wn] + [2.0 * wr for wr, _ in resonances(p)])
    lo, hi = min(eq.wn / 50.0, slow / 10.0), top
    if not (0.0 < lo < hi < math.inf):
        suspects = ", ".join(p.far_from_default()) or "the parameters"
        raise ParameterError(f"{p.MODEL}: the equivalent's poles ({slow:.3g} rad/s slowest, "
                             f"wn = {eq.wn:.3g} rad/s) give no frequency band to sweep; "
                             f"look at {suspects}")
    return lo, hi


def linear_curves(p, w):
    """The mass-spring-damper curve, and for a full model its linearised curve."""
    systems = [("MSD (eqs. 4-10)", linear.msd_statespace(p))]
    if not isinstance(p, MSD):
        systems.append(("linearised full model", linear.linearise(p)))
    return [Curve(label, w, *_responses(p, label, sys, w), exact=_exact(sys))
            for label, sys in systems]


def _responses(p, label, sys, w):
    """(response on w, |DC gain|), refused in one line when the system's matrices are
    not finite, or its response is not, or it has a pole at s = 0 (a singular A)."""
    try:
        if not all(np.all(np.isfinite(m)) for m in (sys.A, sys.B, sys.C, sys.D)):
            raise ArithmeticError
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            h = linear.frequency_response(sys, w)
            dc = abs(linear.frequency_response(sys, [0.0])[0])
        if not (np.all(np.isfinite(h)) and np.isfinite(dc)):
            raise ArithmeticError
        for w_ in caught:  # a response that is fine keeps its warnings
            warnings.warn_explicit(w_.message, w_.category, w_.filename, w_.lineno)
    except (ArithmeticError, np.linalg.LinAlgError):
        suspects = ", ".join(p.far_from_default()) or "the parameters"
        raise ParameterError(f"{p.MODEL}: the {label} has no finite frequency response "
                             f"with these parameters; look at {suspects}") from None
    return h, dc


def _exact(sys):
    return lambda w: linear.frequency_response(sys, [w])[0]


def analysis_band(p, low=None):
    """Frequencies [rad/s] from `low` (default: that of default_band) to ten times the
    fastest mode of the linearised model: wide enough for the loop's crossovers and the
    valve, coil or hydraulic resonances."""
    sys = _system(p)
    fastest = float(np.max(np.abs(np.linalg.eigvals(sys.A))))
    lo = default_band(p)[0] if low is None else low
    return lo, max(10.0 * fastest, 100.0 * lo)


def _system(p):
    return linear.msd_statespace(p) if isinstance(p, MSD) else linear.linearise(p)


def closed_loop_bandwidth(p, low=None):
    """The -3 dB bandwidth [rad/s] of the position loop of `p` linearised about rest
    (the full model with its valve or coil and fluid dynamics), read off its frequency
    response; NaN when the loop is unstable."""
    sys = _system(p)
    if np.max(np.linalg.eigvals(sys.A).real) >= 0:
        return math.nan
    lo, hi = analysis_band(p, low)
    w = np.geomspace(lo, hi, POINTS)
    curve = Curve("linear", w, linear.frequency_response(sys, w),
                  abs(linear.frequency_response(sys, [0.0])[0]), exact=_exact(sys))
    return curve.bandwidth_3db


def loop_margins(p, points=4000):
    """Gain margin [dB] and phase margin [deg] of the position loop of `p` linearised
    about rest, with the frequencies [rad/s] where they are read. The loop is broken
    at the position error: the command enters only through it (GAP·Err + GAD·dErr/dt),
    so the closed loop T = L/(1 + L) gives the loop gain L = T/(1 - T); the velocity
    loop GAS stays closed inside L. An infinite margin (no crossing) is inf."""
    import control

    sys = _system(p)
    lo, hi = analysis_band(p)
    w = np.geomspace(lo / 10.0, hi, points)
    t = linear.frequency_response(sys, w)
    gm, pm, _, wpc, wgc, _ = control.stability_margins(control.frd(t / (1.0 - t), w))
    gm_db = 20.0 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf
    return {"gain_margin_db": gm_db, "phase_margin_deg": float(pm),
            "phase_crossover": float(wpc) if np.isfinite(wpc) else math.nan,
            "gain_crossover": float(wgc) if np.isfinite(wgc) else math.nan}


def settle_time(p):
    """The transient's duration [s]: SETTLE slowest time constants of the linear model."""
    sys = linear.linearise(p) if not isinstance(p, MSD) else linear.msd_statespace(p)
    slowest = np.min(np.abs(np.linalg.eigvals(sys.A).real))
    return SETTLE / slowest


def measure_point(p, amplitude, w, settle, dt, periods=PERIODS):
    """(the fundamental response (complex, [m/m]) of the nonlinear model to A·sin(wt),
    the names of the limits its run reached)."""
    period = 2.0 * math.pi / w
    t_end = (max(math.ceil(settle / period), SETTLE_PERIODS) + periods) * period
    # Keep ~100 samples a period: the fit needs no more, and a slow loop's settling
    # would otherwise store millions of samples per point.
    every = max(1, int(period / (100 * dt)))
    r = simulate(p, signals.Sine(amplitude, w / (2.0 * math.pi)), t_end=t_end, dt=dt,
                 every=every)
    fit = r.t >= t_end - periods * period - 0.5 * dt * every
    t, x = r.t[fit], r.position[fit]
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    (a, b, _), *_ = np.linalg.lstsq(basis, x, rcond=None)
    reached = tuple(name for name in r.limits_reached if name != "sticking")
    return complex(a, b) / amplitude, reached


def measure(p, amplitude, w, dt=None, periods=PERIODS, guide=None):
    """The measured curve of the nonlinear model at command amplitude [m] on the
    frequencies w [rad/s] and the points its own refinement adds where the phase is
    steep (STEP_DEG); dt [s] defaults to linear.accurate_dt; `guide`, a linear Curve
    whose phase the measured one is unwrapped along (default: the linearised model's)."""
    settle = settle_time(p)
    dt = linear.accurate_dt(p) if dt is None else dt
    exact = _exact(linear.linearise(p)) if guide is None else guide.exact
    points = {}
    w = np.unique(np.asarray(w, float))
    budget = len(w) + int(REFINE_SHARE * len(w))
    for _ in range(REFINE_ROUNDS + 1):
        points.update({wi: measure_point(p, amplitude, wi, settle, dt, periods)
                       for wi in w if wi not in points})
        w = np.array(sorted(points))
        curve = Curve(f"measured, A = {amplitude * 1e3:g} mm", w,
                      np.array([points[wi][0] for wi in w]), abs(points[w[0]][0]), amplitude,
                      guide=np.degrees(np.unwrap(np.angle([exact(wi) for wi in w]))),
                      at_limit=tuple(points[wi][1] for wi in w))
        step = np.abs(np.diff(curve.phase_deg))
        steep = np.flatnonzero(step > STEP_DEG)
        steep = steep[np.argsort(-step[steep])][:budget - len(points)]
        if steep.size == 0:
            break
        w = np.sqrt(w[steep] * w[steep + 1])
    return curve


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """The curves of one parameter set, linear first, then measured by amplitude."""

    params: object
    curves: list

    def table(self):
        """Per curve: label, amplitude [m], bandwidths [rad/s] at -3 dB and -90 deg, the
        limits its runs reached."""
        return [{"curve": c.label, "amplitude": c.amplitude, "bandwidth_3db": c.bandwidth_3db,
                 "bandwidth_90": c.bandwidth_90, "limits_reached": c.limits_reached}
                for c in self.curves]

    def to_dict(self):
        """Per curve, the table's row with w [rad/s], gain [dB], unwrapped phase [deg],
        the limits reached at each point, the loop's gain and phase margins read off the
        curve (L = T/(1 - T)) and its peaks at the resonances of the linearised model."""
        res = resonances(self.params) if not isinstance(self.params, MSD) else []
        rows = []
        for c, row in zip(self.curves, self.table()):
            row.update(w=c.w.tolist(), gain_db=c.mag_db.tolist(), phase_deg=c.phase_deg.tolist(),
                       margins=curve_margins(c),
                       peaks=[{"resonance": wr, "damping": z, "peak": c.peak(wr, z)}
                              for wr, z in res])
            if c.at_limit:
                row["at_limit"] = [list(names) for names in c.at_limit]
            rows.append(row)
        return rows

    def plot(self, path=None, name=None):
        return plot_bode(self, path, name)


def default_amplitudes(p, curve):
    """DEFAULT_SHARES of the rate-limited amplitude vmax/(wb·|G(wb)|) at the -3 dB
    bandwidth wb of the linearised `curve`, each at most the amplitude whose peak
    position (the curve's peak gain times it) stays within STROKE_SHARE of the stroke
    XJM, rounded to two digits [m], repeats dropped."""
    wb = curve.bandwidth_3db
    limit = rate_limit(p) / (wb * abs(curve.exact(wb)))
    stroke = STROKE_SHARE * getattr(p, "XJM", math.inf) / max(1.0, float(np.max(np.abs(curve.h))))
    out = []
    for share in DEFAULT_SHARES:
        a = float(f"{min(share * limit, stroke):.2g}")
        if a not in out:
            out.append(a)
    return out


def curve_margins(c):
    """Gain margin [dB] and phase margin [deg] of the loop L = T/(1 - T) read off the
    curve's samples (freqresp.loop_margins has the linearised loop's, on a fine grid)."""
    import control

    t = c.h
    with np.errstate(divide="ignore", invalid="ignore"):
        loop = t / (1.0 - t)
    # T within 1e-9 of 1 (a damping to the command that dwarfs the rest) leaves 1 - T
    # to rounding: the loop gain there is too large to resolve, its phase noise, and no
    # crossover is read at those samples; the others still tell.
    ok = np.isfinite(loop) & (np.abs(1.0 - t) > 1e-9 * np.abs(t))
    if ok.sum() < 2:
        return {"gain_margin_db": math.inf, "phase_margin_deg": math.inf,
                "phase_crossover": math.nan, "gain_crossover": math.nan}
    with np.errstate(divide="ignore", invalid="ignore"):
        gm, pm, _, wpc, wgc, _ = control.stability_margins(control.frd(loop[ok], c.w[ok]))
    return {"gain_margin_db": 20.0 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf,
            "phase_margin_deg": float(pm), "phase_crossover": float(wpc),
            "gain_crossover": float(wgc)}


def analyse(p, amplitudes=None, w=None, measured_w=None, dt=None):
    """Bode curves of `p`: its mass-spring-damper, its linearisation and, for a full
    model, stepped-sine measurements at each command amplitude (default:
    default_amplitudes): numbers [m] or text with a unit, all read before the first
    measurement; an error names `amplitudes`."""
    lo, hi = default_band(p)
    full = not isinstance(p, MSD)
    if full and amplitudes is not None:  # every amplitude read before any measurement
        one = np.isscalar(amplitudes)  # "1mm" or 1e-3: one amplitude, not its letters
        amplitudes = [amplitude(a) for a in ([amplitudes] if one else amplitudes)]
    if w is None:
        w = np.geomspace(lo, hi, POINTS)
        w = refined(w, p) if full else w
    curves = linear_curves(p, np.asarray(w, float))
    if full:
        amplitudes = default_amplitudes(p, curves[1]) if amplitudes is None else amplitudes
        if measured_w is None:
            measured_w = refined(np.geomspace(lo, hi, MEASURED_POINTS), p, RES_MEASURED)
        curves += [measure(p, a, measured_w, dt, guide=curves[1])
                   for a in amplitudes]
    return FrequencyResponse(p, curves)


def amplitude(text):
    """A sine amplitude [m] (units allowed), which must be positive."""
    value, _ = signals.amount(text, ("m",), "amplitudes")
    if value <= 0:
        raise SignalError(f"amplitudes: {text!r} is not allowed; use a positive amplitude")
    return value


def plot_bode(fr, path=None, name=None):
    """Gain [dB] and unwrapped phase [deg] against frequency [Hz], every curve on one
    figure, the bandwidths in the legend; measured points at which a limit was reached
    drawn as crosses, the limits named in the legend. `name` says which actuator."""
    from ..base.plots import finish, hz_axis, plt

    fig, (mag, pha) = plt.subplots(2, 1, sharex=True, figsize=(8, 7))
    for c in fr.curves:
        measured = math.isfinite(c.amplitude)
        style = {"marker": "o", "ms": 3, "lw": 1} if measured else {"lw": 1.5}
        label = (f"{c.label}: -3 dB {_hz_text(c.bandwidth_3db)}, "
                 f"-90° {_hz_text(c.bandwidth_90)}")
        if c.limits_reached:
            label += f"; reaches {', '.join(c.limits_reached)} (x)"
        f = c.w / (2.0 * math.pi)
        line, = mag.semilogx(f, c.mag_db, label=label, **style)
        pha.semilogx(f, c.phase_deg, color=line.get_color(), **style)
        hit = np.array([bool(names) for names in c.at_limit]) if c.at_limit else None
        if hit is not None and hit.any():
            for ax, y in ((mag, c.mag_db), (pha, c.phase_deg)):
                ax.plot(f[hit], y[hit], "x", color="k", ms=7, mew=1.5, zorder=5)
    mag.set_ylabel("XJ/ComC [dB]")
    pha.set_ylabel("phase [deg]")
    pha.set_xlabel("frequency [Hz]")
    pha.axhline(-90.0, color="k", lw=0.5, ls=":")
    for ax in (mag, pha):
        ax.grid(True, which="both", alpha=0.3)
    hz_axis(pha)
    fig.legend(*mag.get_legend_handles_labels(), loc="lower center", fontsize=7, ncol=1,
               frameon=False)
    who = f"{fr.params.MODEL.upper()}{' ' + name if name else ''}"
    fig.suptitle(f"{who}: frequency response of the position to sine commands")
    fig.tight_layout(rect=(0, 0.01 + 0.022 * len(fr.curves), 1, 1))
    return finish(fig, path, layout=False)


def _hz_text(w):
    return "not reached" if not math.isfinite(w) else f"{w / (2 * math.pi):.3g} Hz"
