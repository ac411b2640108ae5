"""The one compilation setting of every compiled kernel in the package, and its disk cache.

``@kernel`` compiles a function with numba in nopython mode and caches the machine code on disk.
``error_model="numpy"`` drops Python's zero-division checks from the hot loops: every division
in a kernel has a guarded denominator, so the checks could only cost time.

numba's own cache checks only the source file of the cached function, so a kernel would keep
running stale code after an edit to a kernel it calls in another file. Our kernels' cache is
therefore stamped with a hash of the whole package: any change to any module recompiles them.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from numba import njit
from numba.core import caching

# numba 0.59-0.6x name these with a leading underscore.
_CacheImpl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
InTreeCacheLocator = (getattr(caching, "InTreeCacheLocator", None)
                      or caching._InTreeCacheLocator)

PACKAGE_DIR = Path(__file__).resolve().parent


def _package_digest() -> str:
    h = hashlib.sha256()
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        h.update(str(path.relative_to(PACKAGE_DIR)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


_DIGEST = _package_digest()


class _PackageCacheLocator(InTreeCacheLocator):
    """numba's in-tree cache, with the package digest as every kernel's source stamp."""

    def get_source_stamp(self) -> str:
        return _DIGEST

    @classmethod
    def from_function(cls, py_func, py_file):  # noqa: ANN001, ANN206 - numba's interface
        try:
            Path(py_file).resolve().relative_to(PACKAGE_DIR)
        except ValueError:
            return None  # not ours: numba's usual locators take it
        return super().from_function(py_func, py_file)


if _PackageCacheLocator not in _CacheImpl._locator_classes:
    _CacheImpl._locator_classes.insert(0, _PackageCacheLocator)

kernel = njit(cache=True, error_model="numpy")

#: ``@kernel`` inlined into its callers at numba's IR level: for the small helpers of the
#: vehicle's substep, whose calls would otherwise pay reference counting on every array they
#: take, several times a substep.
kernel_inline = njit(cache=True, error_model="numpy", inline="always")
#: ``@kernel`` that releases the GIL, for the kernels that threads run on parts of a batch at
#: once (``envs.threads.run_parts``).
kernel_nogil = njit(cache=True, error_model="numpy", nogil=True)
