"""The batch's per-car rows and the row indices its compiled step uses must agree."""

from __future__ import annotations

import numpy as np

from tyrewear_gym.envs import EnvConfig, core


def test_car_row_constants_name_the_rows_of_the_buffer():
    batch = core.CarBatch(3, EnvConfig())
    for row, name in enumerate(core.Cars._fields):
        assert getattr(core, "C_" + name.upper()) == row
        assert np.shares_memory(getattr(batch.cars, name), batch._cars[row])
