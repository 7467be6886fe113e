"""Closed-form responses of the two-input mass-spring-damper, from partial fractions.

M x'' + (Cass + Crel) x' + (Kass + Krel) x = F + Crel y' + Krel y, from rest, with
distinct roots r1, r2 of M s² + (Cass + Crel) s + (Kass + Krel).
"""

import numpy as np


def _roots(p):
    roots = np.roots([p.M, p.Cass + p.Crel, p.Kass + p.Krel]).astype(complex)
    assert abs(roots[0] - roots[1]) > 1e-6 * abs(roots[0]), "repeated roots"
    return roots


def step_y(p, amp, t):
    """x(t) for y = amp·H(t): X = amp (Crel s + Krel) / (s (M s² + C s + K))."""
    r1, r2 = _roots(p)
    k = p.Kass + p.Krel
    x = amp * p.Krel / k + 0j
    for r, other in ((r1, r2), (r2, r1)):
        x = x + amp * (p.Crel * r + p.Krel) / (r * p.M * (r - other)) * np.exp(r * t)
    return x.real


def ramp_y(p, slope, t):
    """x(t) for y = slope·t, y' = slope: X = slope (Crel s + Krel) / (s² (M s² + C s + K))."""
    r1, r2 = _roots(p)
    k, c = p.Kass + p.Krel, p.Cass + p.Crel
    x = slope * (p.Krel / k * t + (p.Crel * k - p.Krel * c) / k**2) + 0j
    for r, other in ((r1, r2), (r2, r1)):
        x = x + slope * (p.Crel * r + p.Krel) / (r**2 * p.M * (r - other)) * np.exp(r * t)
    return x.real


def step_force(p, force, t):
    """x(t) for F = force·H(t): X = force / (s (M s² + C s + K))."""
    r1, r2 = _roots(p)
    x = force / (p.Kass + p.Krel) + 0j
    for r, other in ((r1, r2), (r2, r1)):
        x = x + force / (r * p.M * (r - other)) * np.exp(r * t)
    return x.real
