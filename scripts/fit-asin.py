#!/usr/bin/env python3
"""Regenerates ASIN_Q in crates/wingbeat-core/src/kernel/asin.rs.

The kernel evaluates asin(t)/t = 1 + z Q(z), z = t^2 in [0, 1/4], with Q a
polynomial of degree 12. This prints its coefficients, lowest first, from a
Chebyshev fit to the exact Q in 50-digit arithmetic, and the fit's largest
relative error in asin(t)/t once the coefficients are rounded to f64.

Needs mpmath (pip install mpmath); nothing in the build or tests runs it.
"""
import mpmath as mp

mp.mp.dps = 50
TERMS = 13


def q_exact(z):
    if z == 0:
        return mp.mpf(1) / 6
    t = mp.sqrt(z)
    return (mp.asin(t) / t - 1) / z


coeffs, _ = mp.chebyfit(q_exact, [0, mp.mpf(1) / 4], TERMS, error=True)
rounded = [mp.mpf(float(c)) for c in coeffs]  # highest degree first
worst = mp.mpf(0)
for k in range(2001):
    z = mp.mpf(k) / 8000
    q = mp.mpf(0)
    for c in rounded:
        q = q * z + c
    exact = 1 + z * q_exact(z)
    worst = max(worst, abs(1 + z * q - exact) / exact)
for c in reversed(rounded):
    print(f"    {float(c)!r},")
print(f"largest relative error of asin(t)/t with f64 coefficients: {mp.nstr(worst, 3)}")
