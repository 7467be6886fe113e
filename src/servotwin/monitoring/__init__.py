"""The equivalent beside a running actuator: the streaming monitor, its calibration
from nominal records, identification of the equivalent's coefficients, the fault
catalogue and its evaluation harness, health tracking and prognosis (and the optional
ProgPy model). Stands on simulation, equivalence and the analysis' metrics."""
