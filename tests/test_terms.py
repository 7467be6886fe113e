"""Each term of the full models against physics of its own: an adaptive solve_ivp
written here from DESIGN §2.2-2.3 (not from the kernels, nor from servotwin.reference)
over the linear region, and the steady states that isolate one term each: the valve as
a damper, softened by leakage by 1/(1 + GP·CLK/GQ), incompressible or not; the saturated
rate with leakage."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import servotwin as st

EHSA = st.EHSA.default()
EMA = st.EMA.default()
AMP, FREQ = 1e-4, 40.0  # [m], [Hz]: a sine command that stays off every limit
LOAD, LOAD_FREQ = 3000.0, 25.0  # [N], [Hz]
T_END, DT = 0.02, 2e-6  # [s]
W, WL = 2 * math.pi * FREQ, 2 * math.pi * LOAD_FREQ


def command(t):
    return AMP * math.sin(W * t), AMP * W * math.cos(W * t)


def load(t):
    return LOAD * math.sin(WL * t)


def kernel(p):
    return st.simulate(p, st.sine(AMP, FREQ), st.sine(LOAD, LOAD_FREQ), t_end=T_END, dt=DT)


def reference(rhs, y0, t):
    sol = solve_ivp(rhs, (0.0, t[-1]), y0, method="DOP853", t_eval=t, rtol=1e-12,
                    atol=1e-20, max_step=1e-4)
    assert sol.success
    return sol.y


def close(a, b, rel):
    return np.max(np.abs(a - b)) <= rel * np.max(np.abs(b))


# ---- EHSA ---------------------------------------------------------------------------

def ehsa_rhs(p):
    """E1-E5 without limits: first- or second-order valve, the linearised valve with
    leakage CLK, the pressure algebraic or (compressible) a state, load FR opposing."""
    gain = p.GM / p.KSF

    def cor(t, XJ, DXJ):
        c, dc = command(t)
        return p.GAP * (c - XJ) + p.GAD * (dc - DXJ) - p.GAS * DXJ

    def pressure(XS, DXJ):
        # P = GP XS - (GP/GQ)(AJ DXJ + CLK P), solved for P
        return (p.GP * XS - p.GP / p.GQ * p.AJ * DXJ) / (1 + p.GP * p.CLK / p.GQ)

    def piston(t, PJ, XJ, DXJ):
        return (p.AJ * PJ - p.CJ * DXJ - p.Kaer * XJ - load(t)) / p.MJ

    def rhs(t, y):
        if p.valve_order == 2:
            XS, VS, *rest = y
            spool = [VS, p.WSV**2 * (gain * cor(t, *rest[-2:]) - XS) - 2 * p.ZSV * p.WSV * VS]
        else:
            XS, *rest = y
            spool = [(gain * cor(t, *rest[-2:]) - XS) / p.TSV]
        if p.compressible:
            PJ, XJ, DXJ = rest
            flow = p.GQ * XS - p.GQ / p.GP * PJ - p.AJ * DXJ - p.CLK * PJ
            return [*spool, 2 * p.BE / p.VJ * flow, DXJ, piston(t, PJ, XJ, DXJ)]
        XJ, DXJ = rest
        return [*spool, DXJ, piston(t, pressure(XS, DXJ), XJ, DXJ)]

    return rhs, pressure


EHSA_TERMS = {
    "leakage": {"CLK": 1.25e-11},
    "GAD, GAS, Kaer": {"GAD": 0.02, "GAS": 0.06, "Kaer": 5e7, "CLK": 2e-12},
    "compressible with leakage": {"compressible": True, "CLK": 1.25e-11},
    "compressible, second-order valve": {"compressible": True, "CLK": 2e-12, "valve_order": 2,
                                         "WSV": 3e4, "GAS": 0.03},
}


@pytest.mark.parametrize("name", list(EHSA_TERMS))
def test_ehsa_follows_its_equations(name):
    p = EHSA.replace(**EHSA_TERMS[name])
    r = kernel(p)
    assert r.limits_reached == []
    rhs, pressure = ehsa_rhs(p)
    y0 = [0.0] * ((2 if p.valve_order == 2 else 1) + (3 if p.compressible else 2))
    y = reference(rhs, y0, r.t)
    XJ, DXJ = y[-2], y[-1]
    PJ = y[-3] if p.compressible else pressure(y[0], DXJ)
    assert close(r["XJ"], XJ, 1e-6)
    assert close(r["DXJ"], DXJ, 1e-6)
    assert close(r["XS"], y[0], 1e-6)
    assert close(r["PJ"], PJ, 1e-6)


@pytest.mark.parametrize("compressible", [False, True])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_centred_valve_is_a_damper_softened_by_leakage(compressible, sign):
    # GAP = 0: the spool stays centred, and a constant load drives the surface at the
    # steady rate where AJ·PJ = FR + CJ·DXJ with the valve's PJ = -(GP/GQ)·AJ·DXJ/lam
    # (dPJ/dt = 0 gives the same when compressible): DXJ = -FR/(CJ + (GP/GQ)·AJ²/lam),
    # lam = 1 + GP·CLK/GQ = 2 here.
    p = EHSA.replace(GAP=0.0, CLK=1.25e-11, compressible=compressible)
    lam = 1 + p.GP * p.CLK / p.GQ
    assert lam == pytest.approx(2.0)
    fr = sign * 8000.0
    r = st.simulate(p, load=st.step(fr), t_end=0.05)
    rate = -fr / (p.CJ + p.GP / p.GQ * p.AJ**2 / lam)
    assert r["DXJ"][-1] == pytest.approx(rate, rel=1e-6)
    assert r["PJ"][-1] == pytest.approx((fr + p.CJ * rate) / p.AJ, rel=1e-6)
    assert st.equivalent(p).msd.Cass == pytest.approx(-fr / rate, rel=1e-12)


@pytest.mark.parametrize("compressible", [False, True])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_leakage_stiffness_under_a_command_and_a_load(compressible, sign):
    # At rest the valve passes only the leak: PJ = GP·XS/lam, AJ·PJ = FR, and
    # XS = (GM/KSF)·GAP·Err: Err = lam·FR/(GAP·(GM/KSF)·GP·AJ) = lam·FR/Krel0.
    p = EHSA.replace(CLK=1.25e-11, compressible=compressible)
    lam = 1 + p.GP * p.CLK / p.GQ
    krel0 = p.GAP * p.GM / p.KSF * p.GP * p.AJ
    fr = -sign * 4000.0
    r = st.simulate(p, st.step(sign * 5e-4), st.step(fr), t_end=0.2)
    assert r["XJ"][-1] == pytest.approx(sign * 5e-4 - lam * fr / krel0, rel=1e-6)
    assert r["PJ"][-1] == pytest.approx(fr / p.AJ, rel=1e-6)


@pytest.mark.parametrize("compressible", [False, True])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_saturated_rate_with_leakage(compressible, sign):
    # Spool on its stop XSM, no load: PJ·AJ = CJ·V and PJ·lam = GP·XSM - (GP/GQ)·AJ·V,
    # so V = GP·XSM / (CJ·lam/AJ + GP·AJ/GQ).
    p = EHSA.replace(CorM=math.inf, CLK=1.25e-11, compressible=compressible,
                     XJM=math.inf)
    lam = 1 + p.GP * p.CLK / p.GQ
    r = st.simulate(p, st.step(sign * 0.02), t_end=0.05)
    assert np.min(np.abs(r["XS"][-100:])) == pytest.approx(p.XSM, rel=1e-12)
    rate = p.GP * p.XSM / (p.CJ * lam / p.AJ + p.GP * p.AJ / p.GQ)
    assert r["DXJ"][-1] == pytest.approx(sign * rate, rel=1e-6)


# ---- EMA ----------------------------------------------------------------------------

def ema_rhs(p):
    """DESIGN §2.3 and models/ema.py's header without limits: the drive with its current
    loop KI, the coil L, the rotor JM, CM through TG, rigid or a spring-damper KT, CT."""
    rotor = p.JM / p.TG**2

    def rhs(t, y):
        I, XM, VM, XJ, DXJ = y
        c, dc = command(t)
        uc = p.GAP * (c - XJ) + p.GAD * (dc - DXJ) - p.GAS * DXJ
        u = uc + p.KI * (uc / p.R - I)
        vm = DXJ if math.isinf(p.KT) else VM
        dI = (u - p.R * I - p.KE * vm / p.TG) / p.L
        motor = p.GM * I / p.TG
        outer = -p.CJ * DXJ - p.Kaer * XJ - load(t)
        if math.isinf(p.KT):
            acc = (motor - p.CM / p.TG**2 * DXJ + outer) / (rotor + p.MJ)
            return [dI, DXJ, acc, DXJ, acc]
        ft = p.KT * (XM - XJ) + p.CT * (VM - DXJ)
        return [dI, VM, (motor - p.CM / p.TG**2 * VM - ft) / rotor, DXJ,
                (ft + outer) / p.MJ]

    return rhs


EMA_TERMS = {
    "coil, rotor, losses": {"L": 2e-5, "CM": 2e-4, "Kaer": 5e7},
    "GAD, GAS": {"L": 2e-5, "GAD": 20.0, "GAS": 200.0},
    "current loop": {"L": 2e-5, "KI": 2.0},
    "compliant transmission": {"L": 2e-5, "KT": 5e7, "CT": 2e3, "CM": 1e-4},
}


@pytest.mark.parametrize("name", list(EMA_TERMS))
def test_ema_follows_its_equations(name):
    p = EMA.replace(**EMA_TERMS[name])
    r = kernel(p)
    assert r.limits_reached == []
    y = reference(ema_rhs(p), [0.0] * 5, r.t)
    assert close(r["XJ"], y[3], 1e-6)
    assert close(r["DXJ"], y[4], 1e-6)
    assert close(r["I"], y[0], 1e-6)
    assert close(r["XM"], y[1], 1e-6)
    assert close(r["wM"], y[2] / p.TG, 1e-6)


# ---- MSD ----------------------------------------------------------------------------

@pytest.mark.parametrize("amp", [9e-4, -9e-4])
@pytest.mark.parametrize("p", [st.MSD(), st.MSD(Krel=5e8, Kass=2e8),
                               st.MSD(Krel=5e7, Crel=4e4, Cass=1e5)], ids=["step", "stiff", "Crel"])
def test_msd_velocity_is_the_closed_form(p, amp):
    # v(t) = sum over the roots r of amp·(Crel·r + Krel)/(M·(r - other))·e^(rt): the
    # derivative of the step response, jumping at t = 0 to the kick Crel·amp/M.
    r = st.simulate(p, st.step(amp), t_end=0.02, dt=1e-5)
    r1, r2 = np.roots([p.M, p.Cass + p.Crel, p.Kass + p.Krel]).astype(complex)
    v = sum(amp * (p.Crel * a + p.Krel) / (p.M * (a - b)) * np.exp(a * r.t)
            for a, b in ((r1, r2), (r2, r1))).real
    assert np.max(np.abs(r["v"] - v)) <= 1e-9 * np.max(np.abs(v))
    assert r["v"][0] == pytest.approx(p.Crel * amp / p.M, abs=1e-15)


def test_msd_kick_only_for_a_wall_that_jumps():
    # A table holds its first value before t = 0: the wall has always been at 1 mm, so
    # nothing jumps and v(0) = 0; its response is the step's without the kick's share.
    p = st.MSD(Krel=5e7, Crel=4e4, Cass=1e5)
    held = st.simulate(p, st.table([0.0, 0.02], [1e-3, 1e-3]), t_end=0.02, dt=1e-5)
    assert held["v"][0] == 0.0
    jump = st.simulate(p, st.step(1e-3), t_end=0.02, dt=1e-5)
    assert jump["v"][0] == pytest.approx(p.Crel * 1e-3 / p.M, rel=1e-12)


def test_the_stiffness_note_gives_the_papers_residual_error():
    # Kass/(Kass + Krel) of the command stays as error: 2e8/7e8 = 28.6 % (DESIGN §3)
    eq = st.equivalent(EHSA.replace(GAP="1e5 mA/m", Kaer="2e8 N/m"))
    assert any("residual error of 28.6% of the command" in note for note in eq.notes)
