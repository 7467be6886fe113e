"""Adaptive high-accuracy reference solves (scipy solve_ivp) of the full models.

They are written apart from the compiled kernels, in plain Python, so that the tests
bound the fixed-step error against an independent statement of the same equations.
"""
