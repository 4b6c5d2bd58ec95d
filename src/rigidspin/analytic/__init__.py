"""Closed-form solutions, one module per paper family.

- :mod:`rigidspin.analytic.spherical`    Romano (2008) Sec. 3 (sphere, constant torque)
- :mod:`rigidspin.analytic.axisymmetric` Romano (2008) Sec. 4-5 (Theorems 2-5)
- :mod:`rigidspin.analytic.spinup`       Tsiotras & Longuski (1996)
- :mod:`rigidspin.analytic.thrusting`    Beck & Longuski (1994)
"""
