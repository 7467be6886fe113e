"""The paper's equivalence: a full EHSA or EMA -> the two-input mass-spring-damper
(paper eqs. 4-10), with the checks of how far a parameter set is from its exact case.
Stands on the parameters alone (and the MSD's matrices)."""

from .derive import (
    Equivalent,
    crossover,
    ehsa_to_msd,
    ema_to_msd,
    equivalent,
    linear_step,
    rate_limit,
)

__all__ = ["Equivalent", "crossover", "ehsa_to_msd", "ema_to_msd", "equivalent",
           "linear_step", "rate_limit"]
