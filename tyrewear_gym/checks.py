"""One validator per meaning, for every configuration dataclass and public argument.

Each function checks one kind of value and returns it normalised (a Python ``float`` or
``int``), so a numpy scalar (``np.float32(0.1)``, ``np.int64(5)``) is taken as the number it
is, a ``bool`` is never taken for a number, and every error names the argument, the value and
what was expected::

    >>> number("control_period", np.float32(0.5), gt=0.0)
    0.5
    >>> number("time_limit", True, gt=0.0)
    Traceback (most recent call last):
    ...
    tyrewear_gym.checks.ArgumentTypeError: time_limit=True: expected a real number, not bool

A dataclass declares each field's rule once, next to the field, with :func:`field`, and calls
:func:`check_fields` in ``__post_init__``.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

#: Metadata key of :func:`field`'s rule.
_RULE = "tyrewear_rule"


class ArgumentTypeError(TypeError, ValueError):
    """A value of the wrong type (a string or a bool where a number belongs, ...).

    A ``TypeError``, and a ``ValueError`` as well, so that callers that catch either (the
    command lines, ``except ValueError`` around a configuration) see every bad argument, as
    numpy's ``AxisError`` is both a ``ValueError`` and an ``IndexError``.
    """


def _is_real(value: object) -> bool:
    return (isinstance(value, (numbers.Real, np.integer, np.floating))
            and not isinstance(value, (bool, np.bool_)))


def _bounds_text(gt: float | None, ge: float | None, lt: float | None,
                 le: float | None) -> str:
    lower = f"> {gt}" if gt is not None else (f">= {ge}" if ge is not None else "")
    upper = f"< {lt}" if lt is not None else (f"<= {le}" if le is not None else "")
    return " and ".join(t for t in (lower, upper) if t)


def number(name: str, value: object, *, gt: float | None = None, ge: float | None = None,
           lt: float | None = None, le: float | None = None) -> float:
    """A finite real number within the given bounds, as a ``float``.

    Raises :class:`ArgumentTypeError` for anything but a real number (bools and strings
    included), ValueError for NaN, inf or a value out of bounds.
    """
    bounds = _bounds_text(gt, ge, lt, le)
    expected = "a finite number" + (f" {bounds}" if bounds else "")
    if not _is_real(value):
        raise ArgumentTypeError(f"{name}={value!r}: expected a real number, not "
                                f"{type(value).__name__}")
    try:
        x = float(value)
    except OverflowError:  # an int beyond float64's range
        x = math.inf
    if not math.isfinite(x) or (gt is not None and not x > gt) or (ge is not None and x < ge) \
            or (lt is not None and not x < lt) or (le is not None and x > le):
        raise ValueError(f"{name}={value!r}: expected {expected}")
    return x


def integer(name: str, value: object, *, ge: int | None = None, le: int | None = None) -> int:
    """An integer (Python or numpy, never a bool or a float) within the bounds, as an ``int``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral,
                                                                    np.integer)):
        raise ArgumentTypeError(f"{name}={value!r}: expected an integer, not "
                                f"{type(value).__name__}")
    n = int(value)
    if (ge is not None and n < ge) or (le is not None and n > le):
        bounds = _bounds_text(None, ge, None, le)
        raise ValueError(f"{name}={value!r}: expected an integer {bounds}")
    return n


def boolean(name: str, value: object) -> bool:
    """``True`` or ``False`` (Python or numpy), as a ``bool``; never a number or a string."""
    if not isinstance(value, (bool, np.bool_)):
        raise ArgumentTypeError(f"{name}={value!r}: expected True or False, not "
                                f"{type(value).__name__}")
    return bool(value)


def optional(check: Callable[..., Any]) -> Callable[..., Any]:
    """``check`` that also lets ``None`` through."""
    def checked(name: str, value: object, **bounds: Any) -> Any:
        return None if value is None else check(name, value, **bounds)
    return checked


def value_or_range(name: str, value: object, low: float, high: float,
                   allow_none: bool = True) -> tuple[float, float] | None:
    """A number or a ``(low, high)`` pair, as a pair within ``[low, high]`` with
    ``pair[0] <= pair[1]``; ``None`` stays ``None`` when ``allow_none``."""
    if value is None:
        if allow_none:
            return None
        raise ArgumentTypeError(f"{name}=None: expected a number or a (low, high) pair")
    if _is_real(value):
        pair: tuple[object, ...] = (value, value)
    elif isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise ArgumentTypeError(f"{name}={value!r}: expected a number or a (low, high) pair "
                                "of numbers")
    else:
        pair = tuple(value)
    if len(pair) != 2:
        raise ValueError(f"{name}={value!r}: expected a number or a (low, high) pair of numbers")
    lo = number(f"{name}[0]", pair[0], ge=low, le=high)
    hi = number(f"{name}[1]", pair[1], ge=low, le=high)
    if lo > hi:
        raise ValueError(f"{name}={value!r}: expected {low} <= low <= high <= {high}")
    return lo, hi


def field(default: Any = dataclasses.MISSING, *, check: Callable[..., Any],
          default_factory: Any = dataclasses.MISSING, **bounds: Any) -> Any:
    """A dataclass field whose value :func:`check_fields` passes through ``check`` with the
    given bounds (``field(0.1, check=number, gt=0.0)``)."""
    metadata = {_RULE: (check, bounds)}
    if default_factory is not dataclasses.MISSING:
        return dataclasses.field(default_factory=default_factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def check_fields(obj: Any) -> None:
    """Check and normalise every :func:`field` of a (frozen) dataclass instance, in order;
    errors name ``ClassName.field``."""
    owner = type(obj).__name__
    for f in dataclasses.fields(obj):
        rule = f.metadata.get(_RULE)
        if rule is None:
            continue
        check, bounds = rule
        object.__setattr__(obj, f.name, check(f"{owner}.{f.name}", getattr(obj, f.name),
                                              **bounds))


__all__ = ["ArgumentTypeError", "check_fields", "field", "integer", "number",
           "optional", "value_or_range"]
