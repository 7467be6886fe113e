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
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq

from . import linear, signals
from .equivalence import equivalent, rate_limit
from .errors import SignalError
from .params import MSD
from .simulate import simulate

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
MEASURED_POINTS = 16  # frequencies of a measured curve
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

    @property
    def mag_db(self):
        return 20.0 * np.log10(np.abs(self.h))

    @property
    def phase_deg(self):
        return np.degrees(np.unwrap(np.angle(self.h)))

    @property
    def bandwidth_3db(self):
        """The first frequency [rad/s] where the gain falls to `reference`/sqrt(2)
        (half power, -3.01 dB)."""
        def gain(h, _):
            return 20.0 * np.log10(np.abs(h) / self.reference)
        return self._crossing(gain(self.h, None), HALF_POWER_DB, gain)

    @property
    def bandwidth_90(self):
        """The first frequency [rad/s] where the phase lag reaches 90 degrees."""
        def phase(h, k):  # unwrapped about the sample k of the curve
            return self.phase_deg[k] + np.degrees(np.angle(h / self.h[k]))
        return self._crossing(self.phase_deg, -90.0, phase)

    def _crossing(self, y, level, of):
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
        return float(brentq(f, lo, hi, xtol=1e-12 * hi))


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
    loop whose -3 dB point lies far below wn) to 5·wn of the equivalent."""
    eq = equivalent(p)
    m = eq.msd
    slow = float(np.min(np.abs(np.roots([m.M, m.Cass + m.Crel, m.Kass + m.Krel]))))
    return min(eq.wn / 50.0, slow / 10.0), 5.0 * eq.wn


def linear_curves(p, w):
    """The mass-spring-damper curve, and for a full model its linearised curve."""
    systems = [("MSD (eqs. 4-10)", linear.msd_statespace(p))]
    if not isinstance(p, MSD):
        systems.append(("linearised full model", linear.linearise(p)))
    return [Curve(label, w, linear.frequency_response(sys, w),
                  abs(linear.frequency_response(sys, [0.0])[0]),
                  exact=_exact(sys)) for label, sys in systems]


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
    """The fundamental response (complex, [m/m]) of the nonlinear model to A·sin(wt)."""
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
    return complex(a, b) / amplitude


def measure(p, amplitude, w, dt=None, periods=PERIODS):
    """The measured curve of the nonlinear model at command amplitude [m]; dt [s]
    defaults to linear.accurate_dt."""
    settle = settle_time(p)
    dt = linear.accurate_dt(p) if dt is None else dt
    h = np.array([measure_point(p, amplitude, wi, settle, dt, periods) for wi in w])
    return Curve(f"measured, A = {amplitude * 1e3:g} mm", np.asarray(w, float), h,
                 abs(h[0]), amplitude)


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """The curves of one parameter set, linear first, then measured by amplitude."""

    params: object
    curves: list

    def table(self):
        """Per curve: label, amplitude [m], bandwidths [rad/s] at -3 dB and -90 deg."""
        return [{"curve": c.label, "amplitude": c.amplitude, "bandwidth_3db": c.bandwidth_3db,
                 "bandwidth_90": c.bandwidth_90} for c in self.curves]

    def plot(self, path=None):
        return plot_bode(self, path)


def default_amplitudes(p, curve):
    """DEFAULT_SHARES of the rate-limited amplitude vmax/(wb·|G(wb)|) at the -3 dB
    bandwidth wb of the linearised `curve`, rounded to two digits [m]."""
    wb = curve.bandwidth_3db
    limit = rate_limit(p) / (wb * abs(curve.exact(wb)))
    return [float(f"{share * limit:.2g}") for share in DEFAULT_SHARES]


def analyse(p, amplitudes=None, w=None, measured_w=None, dt=None):
    """Bode curves of `p`: its mass-spring-damper, its linearisation and, for a full
    model, stepped-sine measurements at each command amplitude [m] (default:
    default_amplitudes)."""
    lo, hi = default_band(p)
    w = np.geomspace(lo, hi, POINTS) if w is None else np.asarray(w, float)
    curves = linear_curves(p, w)
    if not isinstance(p, MSD):
        amplitudes = default_amplitudes(p, curves[1]) if amplitudes is None else amplitudes
        mw = np.geomspace(lo, hi, MEASURED_POINTS) if measured_w is None else measured_w
        curves += [measure(p, amplitude(a), mw, dt) for a in amplitudes]
    return FrequencyResponse(p, curves)


def amplitude(text):
    """A sine amplitude [m] (units allowed), which must be positive."""
    value, _ = signals.amount(text, ("m",), "--amplitudes")
    if value <= 0:
        raise SignalError(f"--amplitudes: {text!r} is not allowed; use a positive amplitude")
    return value


def plot_bode(fr, path=None):
    """Gain [dB] and phase [deg] against frequency [Hz], every curve on one figure, the
    bandwidths in the legend."""
    from .plots import finish, plt

    fig, (mag, pha) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for c in fr.curves:
        measured = math.isfinite(c.amplitude)
        style = {"marker": "o", "ms": 4, "lw": 1} if measured else {"lw": 1.5}
        label = (f"{c.label}: -3 dB {c.bandwidth_3db / (2 * math.pi):.3g} Hz, "
                 f"-90° {c.bandwidth_90 / (2 * math.pi):.3g} Hz")
        f = c.w / (2.0 * math.pi)
        mag.semilogx(f, c.mag_db, label=label, **style)
        pha.semilogx(f, c.phase_deg, **style)
    mag.set_ylabel("XJ/ComC [dB]")
    pha.set_ylabel("phase [deg]")
    pha.set_xlabel("frequency [Hz]")
    pha.axhline(-90.0, color="k", lw=0.5, ls=":")
    for ax in (mag, pha):
        ax.grid(True, which="both", alpha=0.3)
    mag.legend(loc="lower left", fontsize=7)
    fig.suptitle(f"{fr.params.MODEL.upper()}: frequency response of the position")
    return finish(fig, path)
