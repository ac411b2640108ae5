"""Named tuples of numbers packed into one float64 array, and rebuilt inside a kernel.

numba types and unboxes every element of a tuple argument on every call: the environment's
step took its constants as four tuples (about 80 numbers, some nested), which cost a single
car's step about 2 us of its 10. One array is one pointer. A :class:`PackedRecords` declares
which named tuples go into the array and in which order; :meth:`PackedRecords.pack` writes
them, and :attr:`PackedRecords.unpack` is an inlined kernel, generated from the declaration,
that rebuilds the same named tuples from the array inside compiled code (the same values, bit
for bit: a float64 holds every float, int and bool of a record exactly).

A record's fields are floats, ints, bools or tuples of floats (per wheel, say); the kind and
width of each field are read from an example of the record, and every packed record must match
them.
"""

from __future__ import annotations

import collections
from typing import Any

import numpy as np
from numba import njit

#: Kinds of a field: a float, an int (rebuilt with ``int``), a bool (rebuilt as ``!= 0``);
#: a tuple of floats has its width as its kind.
_FLOAT, _INT, _BOOL = "float", "int", "bool"


def _kind(value: Any) -> str | int:
    if isinstance(value, (bool, np.bool_)):
        return _BOOL
    if isinstance(value, (int, np.integer)):
        return _INT
    if isinstance(value, (float, np.floating)):
        return _FLOAT
    if isinstance(value, tuple) and all(isinstance(v, (float, np.floating)) for v in value):
        return len(value)
    raise TypeError(f"{value!r}: expected a float, int, bool or tuple of floats")


class PackedRecords:
    """Named tuples (``name=example`` each, in order) packed into one float64 array.

    ``unpack(array)`` (compiled, inlined) returns a named tuple ``name`` whose fields are the
    records, each of its example's type; ``pack(**records)`` makes the array.

        >>> from collections import namedtuple
        >>> Gains = namedtuple("Gains", ["k", "steps", "on", "per_wheel"])
        >>> layout = PackedRecords("Args", gains=Gains(1.5, 3, True, (0.1, 0.2)))
        >>> layout.pack(gains=Gains(2.0, 4, False, (0.3, 0.4))).tolist()
        [2.0, 4.0, 0.0, 0.3, 0.4]
        >>> layout.unpack(layout.pack(gains=Gains(2.0, 4, False, (0.3, 0.4)))).gains
        Gains(k=2.0, steps=4, on=False, per_wheel=(0.3, 0.4))
    """

    def __init__(self, name: str, **examples: tuple) -> None:
        self.name = name
        self.types = {key: type(ex) for key, ex in examples.items()}
        self.kinds = {key: {f: _kind(getattr(ex, f)) for f in type(ex)._fields}
                      for key, ex in examples.items()}
        self.size = sum(k if isinstance(k, int) else 1
                        for kinds in self.kinds.values() for k in kinds.values())
        self.record = collections.namedtuple(name, list(examples))  # noqa: PYI024
        self.unpack = self._compile_unpack()

    def _compile_unpack(self):  # noqa: ANN202 - a numba dispatcher
        """The inlined kernel ``unpack(p)``, written out field by field from the kinds."""
        at = 0
        parts = []
        for key, kinds in self.kinds.items():
            items = []
            for kind in kinds.values():
                if kind == _FLOAT:
                    items.append(f"p[{at}]")
                elif kind == _INT:
                    items.append(f"int(p[{at}])")
                elif kind == _BOOL:
                    items.append(f"p[{at}] != 0.0")
                else:
                    items.append("(" + "".join(f"p[{at + j}], " for j in range(kind)) + ")")
                at += kind if isinstance(kind, int) else 1
            parts.append(f"T_{key}({', '.join(items)})")
        source = f"def unpack(p):\n    return Record({', '.join(parts)})\n"
        namespace: dict[str, Any] = {"__name__": __name__, "Record": self.record,
                                     **{f"T_{k}": t for k, t in self.types.items()}}
        exec(source, namespace)  # noqa: S102 - our own source, from the records' fields
        # Not cached: it is only ever inlined into the (cached) kernels that call it.
        return njit(inline="always", error_model="numpy")(namespace["unpack"])

    def pack(self, **records: tuple) -> np.ndarray:
        """The array of ``records`` (each a named tuple of its example's type and kinds)."""
        if set(records) != set(self.kinds):
            raise ValueError(f"records {sorted(records)}: expected {sorted(self.kinds)}")
        out: list[float] = []
        for key, kinds in self.kinds.items():
            rec = records[key]
            if type(rec) is not self.types[key]:
                raise TypeError(f"{key}={rec!r}: expected a {self.types[key].__name__}")
            for field, kind in kinds.items():
                value = getattr(rec, field)
                if _kind(value) != kind:
                    raise ValueError(f"{key}.{field}={value!r}: expected kind {kind!r} "
                                     "(a tuple's kind is its width)")
                out.extend(value if isinstance(kind, int) else (value,))
        return np.array(out, dtype=np.float64)
