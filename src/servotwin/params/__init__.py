"""Parameter sets of the models servotwin knows."""

from .base import ParamSet
from .ehsa import EHSA
from .ema import EMA
from .msd import MSD

# The models by the names the command line, files and results give them.
MODELS = {"ehsa": EHSA, "ema": EMA, "msd": MSD}

__all__ = ["EHSA", "EMA", "MODELS", "MSD", "ParamSet"]
