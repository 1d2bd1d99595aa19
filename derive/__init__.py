"""dhgen: symbolic kinematics and dynamics of serial DH robots, emitted as C, CasADi and numpy."""

import os

# sympy memoises its constructors and sort keys in LRU caches of 1000 entries by default; the
# Newton-Euler trees overflow them, and 100000 entries make the derivation faster (same
# expressions). Read when sympy is first imported, so set before any derive module is.
os.environ.setdefault("SYMPY_CACHE_SIZE", "100000")

__version__ = "0.1.0"
