"""Running a model: `simulate` one run on a time grid (its step size checked, its
initial state given or trimmed), `simulate_batch` many at once, and the `Result` they
return. Stands on the parameters, the compiled models and the equivalence."""
