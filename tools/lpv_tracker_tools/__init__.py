"""Shared helpers of the lpv_tracker Python tools.

- ``model``: the linearised error model of eq. (10)/(12) and the D-region of section 3.1.
- ``synthesis``: the polytopic D-stability LMIs (eqs. 15-19, docs/design.md section 3), cvxpy.
- ``verification``: eigenvalue re-verification on a dense (p, omega_r) grid, ZOH check.
- ``gain_file``: strict reading and atomic writing of gain files (docs/design.md section 6).
"""
