"""Shared test settings."""

import os

# engine "auto" means the compiled kernels here wherever numba imports (as after enough work in a user's
# process): each check of a closed form then runs the compiled path, and the numpy reference is run
# explicitly (engine="numpy", the engine fixtures); the rent-or-buy rule of "auto" itself is tested with
# this variable unset (tests/test_engine_policy.py)
os.environ.setdefault("RIGIDSPIN_ENGINE", "numba")
