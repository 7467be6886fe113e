"""Parameters of the electro-mechanical actuator (EMA), the paper's SMEM (Fig. 8).

A voltage-driven DC-equivalent motor (resistance R, inductance L, back-EMF KE, torque
constant GM) turns a gear and screw of ratio TG [m/rad] that moves the surface MJ.
Defaults (DESIGN §3) are a 270 V drive and a small servo motor whose equivalent has the
default EHSA's M = 200 kg, Krel = 5e7 N/m and Cass = 320050 N·s/m:

    M    = MJ + JM/TG²                = 40 + 1e-5/6.25e-8           = 200 kg
    Krel = GAP·GM/(R·TG)              = 6.25e4·0.1/(0.5·2.5e-4)    = 5e7 N/m
    Cass = CJ + CM/TG² + GM·KE/(R·TG²) = 30 + 20 + 320000          = 320050 N·s/m

TG = 2.5e-4 m/rad is 1.571 mm of travel per motor turn (a 4.712 mm lead screw behind a
3:1 gear). The largest demand of the paper's four cases is the 56.25 V that the step
case asks at t = 0 (GAP·ComC), well under VSAT = 270 V; into the stalled motor it would
drive U/R = 112.5 A, under ISAT = 150 A, and L delays it further. Nonlinearities are present but off by default: an infinite
limit (VSAT, ISAT, XJM) is no limit, KT = inf is a rigid transmission (BL = 0, no
backlash), zero friction (FSJ = FDJ = 0) is none, L = 0 is an instant current.
"""

import math
from dataclasses import dataclass, replace

from ..errors import ParameterError
from .base import ParamSet, option, param

INF = math.inf


@dataclass(frozen=True)
class EMA(ParamSet):
    MODEL = "ema"

    # controller and drive
    GAP: float = param(6.25e4, "V/m", "proportional position gain")
    GAD: float = param(0.0, "V*s/m", "derivative gain on the position error")
    GAS: float = param(0.0, "V*s/m", "velocity-loop gain on DXJ")
    VSAT: float = param(270.0, "V", "drive voltage limit (inf: none)", lo_open=True,
                        allow_inf=True)
    KI: float = param(0.0, "V/A", "inner current-loop gain on the error of I against the "
                                  "demand's stall current (0: voltage drive)")
    # motor
    R: float = param(0.5, "ohm", "winding resistance", lo_open=True)
    L: float = param(2.5e-5, "H", "winding inductance (0: instant current)", display="uH")
    KE: float = param(0.1, "V*s/rad", "back-EMF constant")
    GM: float = param(0.1, "N*m/A", "torque constant", lo_open=True)
    ISAT: float = param(150.0, "A", "motor current limit (inf: none)", lo_open=True,
                        allow_inf=True)
    JM: float = param(1e-5, "kg*m^2", "rotor inertia (with the gear and screw)",
                      display="kg*cm^2")
    CM: float = param(1.25e-6, "N*m*s/rad", "rotor viscous loss coefficient")
    # transmission (gear and screw)
    TG: float = param(2.5e-4, "m/rad", "transmission ratio: screw lead / (2π · gear ratio)",
                      display="mm/rad", lo_open=True)
    KT: float = param(INF, "N/m", "transmission stiffness at the output (inf: rigid)",
                      lo_open=True, allow_inf=True)
    CT: float = param(5e3, "N*s/m", "transmission damping while in contact (finite KT)")
    BL: float = param(0.0, "m", "backlash: total play of the transmission at the output "
                                "(needs a finite KT)", display="mm")
    # output: screw nut and surface
    MJ: float = param(40.0, "kg", "moving mass of nut and surface", lo_open=True)
    CJ: float = param(30.0, "N*s/m", "viscous friction coefficient at the surface")
    Kaer: float = param(0.0, "N/m", "aerodynamic stiffness on the surface")
    XJM: float = param(0.05, "m", "mechanical end stop: |XJ| <= XJM (inf: none)", display="mm",
                       lo_open=True, allow_inf=True)
    FSJ: float = param(0.0, "N", "static (break-away) friction force at the surface")
    FDJ: float = param(0.0, "N", "dynamic (Coulomb) friction force, <= FSJ")
    friction: str = option("borello", "stick-slip law: 'borello' (four-case algorithm) or "
                                      "'karnopp' (velocity band DV)", ("borello", "karnopp"))
    DV: float = param(1e-5, "m/s", "Karnopp stick velocity band", display="mm/s", lo_open=True)

    def _check_relations(self):
        if self.FDJ > self.FSJ:
            raise ParameterError(
                f"FDJ = {self.FDJ:g} N is larger than FSJ = {self.FSJ:g} N; "
                "dynamic friction must not exceed static friction"
            )
        if self.BL > 0 and math.isinf(self.KT):
            raise ParameterError(f"BL = {self.BL:g} m needs a finite transmission stiffness; "
                                 "set KT (N/m) or use BL = 0")
        if math.isfinite(self.KT) and self.JM == 0:
            raise ParameterError(f"KT = {self.KT:g} N/m makes the rotor a second mass; "
                                 "use JM > 0 kg*m^2 or KT = inf (rigid)")

    @property
    def transmission_wn(self):
        """Natural frequency [rad/s] of rotor and surface on the transmission spring KT
        (inf when rigid)."""
        if math.isinf(self.KT):
            return INF
        rotor = self.JM / self.TG**2  # rotor inertia seen at the output [kg]
        return math.sqrt(self.KT * (1.0 / rotor + 1.0 / self.MJ))

    def ideal(self):
        """The linear limit of the model: instant current, no limits, rigid transmission
        without backlash, no friction. It is exactly the paper's mass-spring-damper."""
        return replace(self, L=0.0, VSAT=INF, ISAT=INF, XJM=INF, KT=INF, BL=0.0,
                       FSJ=0.0, FDJ=0.0)
