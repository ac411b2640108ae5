"""Broadcasting glue between the public array functions and the compiled scalar kernels."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def broadcast_inputs(**named: ArrayLike) -> tuple[tuple[int, ...], list[NDArray[np.float64]]]:
    """Broadcast named inputs together; return the common shape and flat float64 copies.

    Raises ValueError naming the first input that holds NaN or inf, or that does not broadcast.
    """
    arrays = []
    for name, value in named.items():
        arr = np.asarray(value, dtype=np.float64)
        if not np.all(np.isfinite(arr)):
            bad = arr[~np.isfinite(arr)].flat[0]
            raise ValueError(f"{name} must be finite, got {bad!r}")
        arrays.append(arr)
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays))
    except ValueError:
        shapes = ", ".join(f"{n}{a.shape}" for n, a in zip(named, arrays))
        raise ValueError(f"inputs do not broadcast together: {shapes}") from None
    flat = [np.ascontiguousarray(np.broadcast_to(a, shape)).ravel() for a in arrays]
    return shape, flat


def shaped(shape: tuple[int, ...], flat: NDArray[np.float64]) -> NDArray[np.float64] | np.float64:
    """Give a flat kernel output the broadcast shape; a 0-d result becomes a numpy scalar."""
    out = flat.reshape(shape)
    return out[()] if shape == () else out


def require_positive(name: str, flat: NDArray[np.float64]) -> None:
    """Raise ValueError naming ``name`` if any element is not > 0."""
    if flat.size and flat.min() <= 0:
        raise ValueError(f"{name} must be > 0, got {flat[flat <= 0][0]!r}")
