"""Parameters of the two-input mass-spring-damper (paper eqs. 1-3).

    M x'' + Cass x' + Kass x + Crel (x' - y') + Krel (x - y) = F

Defaults are the equivalent of the default EHSA (paper Fig. 10).
"""

from dataclasses import dataclass

from .base import ParamSet, param

# The coefficients of the equivalent, in the order identify and calibration list them.
COEFFICIENTS = ("M", "Kass", "Krel", "Crel", "Cass")


@dataclass(frozen=True, repr=False)
class MSD(ParamSet):
    MODEL = "msd"

    M: float = param(200.0, "kg", "mass (the surface and what moves with it)", lo_open=True)
    Kass: float = param(0.0, "N/m", "absolute stiffness (aerodynamic)")
    Krel: float = param(5e7, "N/m", "relative stiffness to the wall y (position loop gain)")
    Crel: float = param(0.0, "N*s/m", "relative damping to the wall y (derivative gain)")
    Cass: float = param(320050.0, "N*s/m", "absolute damping (valve, viscous, velocity loop)")

    @property
    def wn(self):
        """Undamped natural frequency sqrt((Kass + Krel)/M) [rad/s]."""
        return ((self.Kass + self.Krel) / self.M) ** 0.5

    @property
    def zeta(self):
        """Damping ratio (Cass + Crel) / (2 sqrt(M (Kass + Krel))) [-]."""
        k = self.Kass + self.Krel
        return (self.Cass + self.Crel) / (2.0 * (self.M * k) ** 0.5) if k > 0 else float("inf")
