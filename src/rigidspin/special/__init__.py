"""Special functions used by the closed-form solutions.

Each function is vectorised over numpy arrays and checked against mpmath in
``tests/special``.
"""
