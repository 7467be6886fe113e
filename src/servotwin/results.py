"""A simulation result: the time grid, named channels in SI, and what limits it met."""

from dataclasses import dataclass, field

import numpy as np

from .files import write_table


@dataclass(eq=False)
class Result:
    """One run of one model.

    `channels` maps the paper's signal names to arrays on `t` [s]; `units` gives each
    one's SI unit. `limits` holds, per limit the model can reach, the fraction of steps
    spent at it (empty for the linear mass-spring-damper).
    """

    model: str
    params: object
    t: np.ndarray
    channels: dict
    units: dict
    limits: dict = field(default_factory=dict)

    def __getitem__(self, name):
        return self.t if name == "t" else self.channels[name]

    @property
    def position(self):
        """The output position: XJ for the full models, x for the mass-spring-damper."""
        return self.channels["x" if self.model == "msd" else "XJ"]

    @property
    def limits_reached(self):
        return [name for name, share in self.limits.items() if share > 0]

    def to_pandas(self):
        import pandas as pd

        frame = pd.DataFrame({"t": self.t, **self.channels})
        frame.attrs["units"] = {"t": "s", **self.units}
        frame.attrs["model"] = self.model
        return frame

    def write(self, path):
        """Write CSV or Parquet with the paper's column names, in SI."""
        write_table(self.to_pandas(), path)

    def plot(self, path=None, channels=None):
        from .plots import plot_result

        return plot_result(self, path, channels)
