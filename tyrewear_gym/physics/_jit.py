"""The one compilation setting every compiled kernel of the package shares."""

from numba import njit

#: ``@kernel`` compiles a function with numba, cached on disk. ``error_model="numpy"`` drops
#: Python's zero-division checks from the hot loops: every division in a kernel has a guarded
#: denominator, so the checks could only cost time.
kernel = njit(cache=True, error_model="numpy")
