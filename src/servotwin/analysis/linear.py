"""Linear models: the full models linearised about an operating point, and the
mass-spring-damper, as python-control systems.

A full model is linearised by a central-difference Jacobian of its compiled `rates`
function (the same function its fixed-step kernel integrates), each state and input
stepped by a small fraction of its typical size so that every column is equally well
conditioned. The models are piecewise affine away from their limits, so the differences
are exact up to rounding while the step stays inside one piece. Friction is left out: it
has no derivative at rest.

Inputs of a linearised full model: ComC [m], dComC [m/s], FR [N] (the command rate is an
input of its own, as in the kernels; `command_system` ties it to the command). States:
those of the kernel that are dynamic at the operating point, in the kernel's units (an
instant valve has no XS state, an incompressible fluid no PJ state, a rigid EMA no rotor
states XM, VM besides XJ, DXJ). Outputs: the states.

The mass-spring-damper is linear already: `msd_statespace` is exact, with inputs
y [m], dy [m/s], F [N], states x [m], v [m/s] and output x.
"""

import control
import numpy as np

from ..equivalence.derive import equivalent
from ..errors import ParameterError
from ..simulation.simulate import DEFAULT_DT, FULL_MODELS, fastest_modes
from ..simulation.stepsize import ACCURATE, jacobian

INPUTS = ("ComC", "dComC", "FR")
INPUT_SCALES = np.array([1e-3, 1e-2, 1e3])  # typical sizes of ComC [m], dComC [m/s], FR [N]
EPS = 1e-6  # difference step as a fraction of a typical size


def module_of(p):
    """The kernel module of a full-model parameter set."""
    module = FULL_MODELS.get(type(p))
    if module is None:
        raise ParameterError(f"linearise: {type(p).__name__} is not a full model; use one of "
                             f"{', '.join(c.__name__ for c in FULL_MODELS)}")
    return module


def accurate_dt(p):
    """The default time step [s], or a finer one when the fastest mode of the full
    model `p` at rest asks for it (h·|λ| <= stepsize.ACCURATE)."""
    fastest = float(np.max(np.abs(fastest_modes(module_of(p), p))))
    return min(DEFAULT_DT, ACCURATE / fastest) if fastest > 0 else DEFAULT_DT


def jacobians(p, state=None, inputs=(0.0, 0.0, 0.0)):
    """A = df/dx and B = df/du of a full model at (state, inputs), all kernel states."""
    module = module_of(p)
    P = p.replace(FSJ=0.0, FDJ=0.0).to_array()
    x0 = module.initial_state(p) if state is None else np.asarray(state, float)
    u0 = np.asarray(inputs, float)

    def f(x, u):
        return np.asarray(module.rates(*x, u[0], u[1], u[2], P, False, 0.0)[:len(x0)])

    return (jacobian(lambda x: f(x, u0), x0, module.STATE_SCALES, EPS),
            jacobian(lambda u: f(x0, u), u0, INPUT_SCALES, EPS), module.STATES)


def linearise(p, state=None, inputs=(0.0, 0.0, 0.0)):
    """The full model `p` linearised about `state` (default: rest) under constant
    `inputs` (ComC [m], dComC [m/s], FR [N]): a control.StateSpace with named inputs
    ComC, dComC, FR, the dynamic states and the same states as outputs. The rates at
    the point itself are dropped: choose an equilibrium for a meaningful model."""
    a, b, names = jacobians(p, state, inputs)
    keep = [j for j in range(len(names)) if not (_inert(a, b, j) or _copy(a, b, j))]
    a, b = a[np.ix_(keep, keep)], b[keep]
    states = [names[j] for j in keep]
    return control.ss(a, b, np.eye(len(keep)), np.zeros((len(keep), 3)), inputs=list(INPUTS),
                      states=states, outputs=states, name=f"{p.MODEL}_linear")


def _inert(a, b, j):
    """State j neither moves nor acts (an instant valve's XS, an incompressible PJ)."""
    return not (np.any(a[j]) or np.any(a[:, j]) or np.any(b[j]))


def _copy(a, b, j):
    """State j acts on nothing and moves as a later state does (a rigid EMA's rotor XM,
    VM, which repeat XJ, DXJ)."""
    return not np.any(a[:, j]) and any(np.array_equal(a[j], a[k]) and np.array_equal(b[j], b[k])
                                       for k in range(j + 1, len(a)))


def msd_statespace(p):
    """The mass-spring-damper of `p` (an MSD, or a full model through eqs. 4-10):
    inputs y, dy, F; states x, v; output x."""
    return equivalent(p).to_statespace()


def msd_tf(p):
    """The mass-spring-damper of `p` as transfer functions from y, dy, F to x, with the
    coefficients of eq. 1: (Krel, Crel, 1) / (M s² + (Cass + Crel) s + Kass + Krel)."""
    m = equivalent(p).msd
    den = [m.M, m.Cass + m.Crel, m.Kass + m.Krel]
    return control.tf([[[m.Krel], [m.Crel], [1.0]]], [[den, den, den]], inputs=["y", "dy", "F"],
                      outputs=["x"], name=f"{p.MODEL}_msd")


def command_system(sys, output=None):
    """The single-input system from the position command to `output` (default: the
    position XJ or x), the rate input driven by the command's derivative. The first
    input of `sys` is the command, the second its rate; since s·C(sI - A)⁻¹B = CA(sI -
    A)⁻¹B + CB, the realisation is exact and proper when the rate does not feed
    `output` directly."""
    output = output or _position(sys)
    k = sys.output_labels.index(output)
    a, b, c, d = sys.A, sys.B, sys.C[k:k + 1], sys.D[k:k + 1]
    if d[0, 1] != 0.0:
        raise ParameterError(f"command_system: the command rate feeds {output} directly; "
                             "its response to the command is not proper")
    return control.ss(a, b[:, :1] + a @ b[:, 1:2], c, d[:, :1] + c @ b[:, 1:2],
                      inputs=[sys.input_labels[0]], states=sys.state_labels, outputs=[output])


def command_tf(sys, output=None):
    """command_system as a transfer function."""
    h = control.ss2tf(command_system(sys, output))
    return control.tf(h.num, h.den, inputs=h.input_labels, outputs=h.output_labels)


def load_tf(sys, output=None):
    """The transfer function from the load input (the third) to `output`: the external
    load FR [N] of a full model, which opposes motion, but the force F = -FR of the MSD,
    so the two have opposite signs for the same servo."""
    output = output or _position(sys)
    h = control.ss2tf(sys[output, sys.input_labels[2]])
    return control.tf(h.num, h.den, inputs=[sys.input_labels[2]], outputs=[output])


def _position(sys):
    return "XJ" if "XJ" in sys.output_labels else "x"


def frequency_response(sys, w, output=None):
    """The complex response [output/command] at `w` [rad/s] from the command (with its
    rate, s times the command) to `output`, evaluated on the state-space form: it
    takes the two input columns apart, which avoids the cancellation inside the
    combined realisation of command_system."""
    output = output or _position(sys)
    k = sys.output_labels.index(output)
    w = np.asarray(w, float)
    A, B = np.asarray(sys.A), np.asarray(sys.B)
    # C (jw I - A)^-1 B + D at every w in one batched solve; a pole on jw (a singular A
    # at w = 0) raises LinAlgError, where python-control would turn to the zeros
    shifted = 1j * w[:, None, None] * np.eye(A.shape[0]) - A
    x = np.linalg.solve(shifted, np.broadcast_to(B, (len(w),) + B.shape))
    h = np.asarray(sys.C)[k] @ x + np.asarray(sys.D)[k]
    return h[:, 0] + 1j * w * h[:, 1]
