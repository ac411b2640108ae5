"""PackedRecords: named tuples into one float64 array and back in compiled code, bit for bit."""

from __future__ import annotations

import collections
import math
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from tyrewear_gym._packed import PackedRecords

Gains = collections.namedtuple("Gains", ["k", "steps", "on", "per_wheel"])  # noqa: PYI024
Other = collections.namedtuple("Other", ["a", "b"])  # noqa: PYI024

LAYOUT = PackedRecords("Args", gains=Gains(1.5, 3, True, (0.1, 0.2, 0.3)), other=Other(0.0, 0.0))
_unpack = LAYOUT.unpack


@njit
def _roundtrip(p):
    """What a kernel sees: the records rebuilt from the array."""
    r = _unpack(p)
    return r.gains, r.other


def _bits(x: float) -> bytes:
    return struct.pack("<d", x)


def test_size_and_order_follow_the_declaration():
    assert LAYOUT.size == 1 + 1 + 1 + 3 + 2
    p = LAYOUT.pack(gains=Gains(2.0, 7, False, (4.0, 5.0, 6.0)), other=Other(8.0, 9.0))
    assert p.dtype == np.float64 and p.tolist() == [2.0, 7.0, 0.0, 4.0, 5.0, 6.0, 8.0, 9.0]


finite_or_not = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True)


@settings(max_examples=50, deadline=None)
@given(k=finite_or_not, steps=st.integers(-2**52, 2**52), on=st.booleans(),
       wheels=st.tuples(finite_or_not, finite_or_not, finite_or_not),
       a=finite_or_not, b=finite_or_not)
def test_a_kernel_gets_back_every_value_bit_for_bit(k, steps, on, wheels, a, b):
    gains, other = _roundtrip(LAYOUT.pack(gains=Gains(k, steps, on, wheels), other=Other(a, b)))
    assert type(gains.steps) is int and gains.steps == steps
    assert type(gains.on) is bool and gains.on is on
    for got, want in zip((gains.k, *gains.per_wheel, other.a, other.b), (k, *wheels, a, b)):
        assert _bits(got) == _bits(want) or (math.isnan(got) and math.isnan(want))


def test_the_unpacked_records_are_the_declared_types():
    gains, other = _roundtrip(LAYOUT.pack(gains=Gains(1.0, 2, True, (1.0, 2.0, 3.0)),
                                          other=Other(1.0, 2.0)))
    assert gains == Gains(1.0, 2, True, (1.0, 2.0, 3.0)) and other == Other(1.0, 2.0)
    assert type(gains) is Gains and type(other) is Other


@pytest.mark.parametrize("field, value, expected", [
    ("per_wheel", (1.0, 2.0), "per_wheel=\\(1.0, 2.0\\): expected kind 3"),
    ("steps", 2.0, "steps=2.0: expected kind 'int'"),
    ("on", 1, "on=1: expected kind 'bool'"),
    ("k", "fast", "'fast': expected a float, int, bool or tuple of floats"),
])
def test_a_record_unlike_its_example_is_refused_naming_the_field(field, value, expected):
    gains = Gains(1.0, 2, True, (1.0, 2.0, 3.0))._replace(**{field: value})
    with pytest.raises((ValueError, TypeError), match=expected):
        LAYOUT.pack(gains=gains, other=Other(1.0, 2.0))


def test_missing_or_mistyped_records_are_refused():
    with pytest.raises(ValueError, match=r"records \['gains'\]: expected \['gains', 'other'\]"):
        LAYOUT.pack(gains=Gains(1.0, 2, True, (1.0, 2.0, 3.0)))
    with pytest.raises(TypeError, match="other=.*expected a Other"):
        LAYOUT.pack(gains=Gains(1.0, 2, True, (1.0, 2.0, 3.0)), other=(1.0, 2.0))
