"""What the equivalent is put to: full and equivalent compared, step metrics, the
linearisation and frequency response, validity maps, loop design, parameter sweeps
and the paper's cases. Stands on simulation and equivalence."""
