"""Parameter sets of the models servotwin knows."""

from .base import ParamSet
from .ehsa import EHSA
from .ema import EMA
from .msd import MSD

__all__ = ["EHSA", "EMA", "MSD", "ParamSet"]
