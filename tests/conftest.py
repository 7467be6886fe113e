"""The suite runs headless and alike on every machine: figures on Agg (servotwin itself
leaves the backend to the user; tests/test_plots_backend.py checks that), set before
any test imports matplotlib and inherited by the command lines tests start."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
