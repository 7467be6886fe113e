"""Parameter sets of the models servotwin knows."""

from .base import ParamSet
from .ehsa import EHSA
from .msd import MSD

__all__ = ["EHSA", "MSD", "ParamSet"]
