"""The state's named views and the row indices the compiled step uses must agree."""

from __future__ import annotations

import pickle

import numpy as np

from tyrewear_gym.vehicle import VehicleOutputs, VehicleParams, initial_state
from tyrewear_gym.vehicle import state as vs


def test_row_constants_name_the_rows_of_the_buffers():
    st = initial_state(3, VehicleParams(), speed=[1.0, 2.0, 3.0])
    scalars, wheels = st.buffers
    out = VehicleOutputs.empty(3)
    assert VehicleOutputs._fields == vs.OUTPUT_FIELDS
    assert st._fields == vs.SCALAR_FIELDS + vs.WHEEL_FIELDS
    for prefix, names, buffer, views in (("S_", vs.SCALAR_FIELDS, scalars, st),
                                         ("W_", vs.WHEEL_FIELDS, wheels, st),
                                         ("O_", vs.OUTPUT_FIELDS, out.buffer, out)):
        for row, name in enumerate(names):
            assert getattr(vs, prefix + name.upper()) == row
            view = getattr(views, name)
            assert np.shares_memory(view, buffer[row]) and view.shape == buffer[row].shape


def test_views_survive_pickling_linked_to_their_buffers():
    st = initial_state(2, VehicleParams(), speed=5.0)
    back = pickle.loads(pickle.dumps(st))
    scalars, _ = back.buffers
    scalars[vs.S_VX, 1] = 7.0
    assert back.vx[1] == 7.0 and st.vx[1] == 5.0
