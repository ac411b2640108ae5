"""The thesis' Chapter 7 study (MODEL.md section 8): simulation, outputs, conclusions."""

from __future__ import annotations

import ast
import csv
import dataclasses
import importlib
import inspect
import math
import re
import subprocess
import sys
from collections import Counter

import numpy as np
import pytest

from tyrewear_gym.physics import TyreParams, TyreState, kinematics_from_slip, step_tyre
from tyrewear_gym.physics.tyre import tyre_step_kernel
from tyrewear_gym.studies import thesis
from tyrewear_gym.studies.thesis import (
    EXPERIMENTS,
    REFERENCE,
    check_conclusions,
    main,
    power_law_fit,
    run_chapter7,
    simulate_constant_speed,
)

#: The thesis' calibration, which the Chapter 7 study runs on.
THESIS = TyreParams.thesis()

#: What the brief and MODEL.md section 8 list, written out independently of the module's data.
EXPECTED_SETTINGS = {
    "air_temperature": [253.0, 295.0, 313.0],
    "load": [2500.0, 3750.0, 5000.0, 6250.0],
    "speed": [30.0, 60.0, 90.0, 120.0],
    "slip_ratio": [0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10],
    "slip_angle": [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0],
}
COLUMNS = ["experiment", "setting", "distance_m", "temperature_K", "pressure_Pa", "mu_sliding",
           "wear_mm3"]
FIGURES = [f"{name}.png" for name in EXPECTED_SETTINGS]
#: The most metres of simulation the whole study may drive (33 runs of 2 km: 66,000 m).
STUDY_METRES_LIMIT = 70_000


@pytest.fixture(scope="module")
def results():
    return run_chapter7()


@pytest.fixture(scope="module")
def cli_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("chapter7") / "nested" / "dir"
    main(["--out", str(out)])
    return out


# --- the simulation ---------------------------------------------------------------------------


def interpreted_run(speed, fz, kappa, alpha, t_amb, n, params=THESIS):
    """The thesis' loop written plainly: one interpreted tyre step per metre."""
    vy, vc = kinematics_from_slip(speed, kappa, alpha)
    c = params.consts()
    t, wear, work = params.t_cold, 0.0, 0.0
    rows = []
    for _ in range(n):
        r = tyre_step_kernel.py_func(t, t, wear, work, speed, float(vy), float(vc), fz, t_amb,
                                     1.0, 1.0 / speed, c)
        t, wear, work = r.temperature, r.wear_volume, r.friction_work
        rows.append((r.temperature, r.pressure, r.mu_k, r.wear_volume))
    return np.array(rows)


@pytest.mark.parametrize("speed,fz,kappa,alpha,t_amb", [
    (60 / 3.6, 3750.0, 0.005, 0.0, 295.0),
    (30.0, 6000.0, 0.08, math.radians(4.0), 253.0),
    (5.0, 2000.0, -1.0, 0.0, 313.0),  # locked wheel
])
def test_compiled_run_equals_interpreted_steps(speed, fz, kappa, alpha, t_amb):
    """Also guards against stale numba caches of the loop or the step it inlines."""
    run = simulate_constant_speed(speed, fz, kappa, alpha, t_amb, distance=50.0)
    ref = interpreted_run(speed, fz, kappa, alpha, t_amb, 50)
    np.testing.assert_allclose(run.temperature_K, ref[:, 0], rtol=1e-12)
    np.testing.assert_allclose(run.pressure_Pa, ref[:, 1], rtol=1e-12)
    np.testing.assert_allclose(run.mu_sliding, ref[:, 2], rtol=1e-12)
    np.testing.assert_allclose(run.wear_mm3, ref[:, 3] * 1e9, rtol=1e-12)


def test_run_equals_step_tyre_loop():
    speed, kappa, alpha = 25.0, 0.03, math.radians(1.5)
    run = simulate_constant_speed(speed, 4000.0, kappa, alpha, 280.0, distance=30.0,
                                  t_initial=300.0)
    vy, vc = kinematics_from_slip(speed, kappa, alpha)
    state = TyreState.new(temperature=300.0, params=THESIS)
    for i in range(30):
        state, out = step_tyre(state, speed, vy, vc, 4000.0, 280.0, 1.0 / speed, THESIS)
        assert run.temperature_K[i] == pytest.approx(state.temperature, rel=1e-12)
        assert run.sliding_work_J[i] == pytest.approx(state.friction_work, rel=1e-12)
        assert (run.fx[i], run.fy[i]) == pytest.approx((out.fx, out.fy), rel=1e-12)


def test_run_shape_units_and_immutability():
    run = simulate_constant_speed(**dataclasses.asdict(REFERENCE))
    n = 2000
    for field in ("distance_m", "temperature_K", "pressure_Pa", "mu_sliding", "wear_mm3",
                  "sliding_work_J", "fx", "fy"):
        arr = getattr(run, field)
        assert arr.shape == (n,) and np.all(np.isfinite(arr))
        with pytest.raises(ValueError):
            arr[0] = 0.0
    np.testing.assert_array_equal(run.distance_m, np.arange(1, n + 1))
    np.testing.assert_allclose(run.time_s, run.distance_m / run.speed)
    assert np.all(np.diff(run.wear_mm3) > 0) and np.all(np.diff(run.sliding_work_J) > 0)
    assert run.fy[-1] == 0.0 and run.fx[-1] > 0  # driving straight ahead
    assert simulate_constant_speed(10.0, 3000.0, 0.0, 0.0, 295.0, distance=1.9).distance_m.size == 1


def test_one_compiled_loop_serves_every_call():
    # Bounded work, not seconds (a loaded machine's clock says nothing): repeated runs, of any
    # length and operating point, reuse the one compiled loop instead of compiling again.
    from tyrewear_gym.studies.thesis import simulation

    simulate_constant_speed(20.0, 3750.0, 0.01, 0.0, 295.0, distance=10.0)
    compiled = len(simulation._constant_speed_loop.signatures)
    for speed, distance in ((20.0, 500.0), (35.0, 3000.0), (5.0, 1.0)):
        simulate_constant_speed(speed, 3750.0, 0.01, 0.02, 295.0, distance=distance)
    assert len(simulation._constant_speed_loop.signatures) == compiled == 1


@pytest.mark.parametrize("name,kwargs", [
    ("speed", {"speed": 0.0}),
    ("speed", {"speed": -1.0}),
    ("speed", {"speed": math.nan}),
    ("fz", {"fz": 0.0}),
    ("slip_angle", {"slip_angle": math.pi / 2}),
    ("slip_angle", {"slip_angle": -2.0}),
    ("slip_ratio", {"slip_ratio": math.inf}),
    ("t_amb", {"t_amb": 0.0}),
    ("distance", {"distance": 0.5}),
    ("t_initial", {"t_initial": -5.0}),
    ("surface", {"surface": 0.0}),
])
def test_validation(name, kwargs):
    args = {"speed": 16.0, "fz": 3750.0, "slip_ratio": 0.005, "slip_angle": 0.0, "t_amb": 295.0}
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        simulate_constant_speed(**args)


def test_experiment_inputs_are_si():
    speed = thesis.experiment("speed").inputs(90.0)
    assert speed["speed"] == pytest.approx(25.0) and speed["fz"] == REFERENCE.fz
    angle = thesis.experiment("slip_angle").inputs(2.0)
    assert angle["slip_angle"] == pytest.approx(math.radians(2.0))
    assert angle["slip_ratio"] == 0.005  # the slip-angle sweep runs at kappa 0.005
    with pytest.raises(ValueError, match="unknown experiment"):
        thesis.experiment("rain")


def test_reference_case():
    assert REFERENCE.speed == pytest.approx(60 / 3.6)
    assert (REFERENCE.fz, REFERENCE.slip_ratio, REFERENCE.slip_angle) == (3750.0, 0.005, 0.0)
    assert (REFERENCE.t_amb, REFERENCE.t_initial, REFERENCE.distance) == (295.0, 295.0, 2000.0)


def test_power_law_fit_recovers_exponent():
    x = np.array([0.0, 1.0, 2.0, 3.0, 5.0])
    fit = power_law_fit(x, 3.0 * x**2.5)
    assert fit.exponent == pytest.approx(2.5) and fit.prefactor == pytest.approx(3.0)
    assert fit.r_squared == pytest.approx(1.0)
    with pytest.raises(ValueError):
        power_law_fit([0.0, 1.0, 2.0], [0.0, 1.0, 2.0])


# --- the study --------------------------------------------------------------------------------


def test_experiments_as_listed(results):
    assert {e.name: list(e.settings) for e in EXPERIMENTS} == EXPECTED_SETTINGS
    assert [r.experiment.name for r in results.experiments] == list(EXPECTED_SETTINGS)
    assert all(len(r.runs) == len(r.experiment.settings) for r in results.experiments)


def test_every_conclusion_holds(results):
    conclusions = check_conclusions(results)
    assert len(conclusions) == 10
    failing = [f"{c.name}: {c.value_text}" for c in conclusions if not c.holds]
    assert not failing, failing


def test_thesis_temperatures_close(results):
    comparisons = thesis.temperature_comparison(results.params)
    assert [c.case.thesis_K for c in comparisons] == [296.0, 300.0, 304.0, 312.0, 318.0]
    assert thesis.rms_deviation(comparisons) < 2.5  # MODEL.md section 5: "about 2 K RMS"
    assert all(abs(c.deviation) < 5.0 for c in comparisons)


def test_reference_wear_matches_dunlop(results):
    ref = results["speed"].runs[1]
    assert ref.speed == pytest.approx(60 / 3.6)
    assert ref.steady_wear_rate() == pytest.approx(results.params.reference_wear_rate, rel=0.01)


def test_distance_to_steady_state_definition():
    d, t_steady = thesis.distance_to_steady_state(dataclasses.asdict(REFERENCE))
    long_run = simulate_constant_speed(**(dataclasses.asdict(REFERENCE)
                                          | {"distance": d + 10}))
    band = thesis.SETTLING_FRACTION * (t_steady - REFERENCE.t_initial)
    assert abs(long_run.temperature_K[int(d) - 1] - t_steady) <= band
    assert abs(long_run.temperature_K[int(d) - 2] - t_steady) > band


def test_study_work_is_bounded(results, cli_out):
    # Work, not seconds: one simulation per setting of every experiment, at most
    # STUDY_METRES_LIMIT metres in all (the study's time is printed in summary.md), and the
    # command line runs the same study.
    runs = results.all_runs()
    assert len(runs) == sum(len(e.settings) for e in EXPERIMENTS)
    assert sum(run.distance_m.size for _, _, run in runs) <= STUDY_METRES_LIMIT
    assert (cli_out / "summary.md").is_file()


def test_cli_writes_all_files(cli_out):
    out = cli_out
    assert sorted(p.name for p in out.iterdir()) == sorted(["chapter7.csv", "summary.md",
                                                            *FIGURES])
    for name in FIGURES:
        data = (out / name).read_bytes()
        assert data.startswith(b"\x89PNG") and len(data) > 10_000


def test_csv_columns_and_rows(cli_out):
    out = cli_out
    with open(out / "chapter7.csv", newline="") as f:
        reader = csv.reader(f)
        assert next(reader) == COLUMNS
        rows = list(reader)
    counts = Counter((r[0], float(r[1])) for r in rows)
    expected = {(name, s) for name, settings in EXPECTED_SETTINGS.items() for s in settings}
    assert set(counts) == expected
    assert all(n == 2000 for n in counts.values())
    assert len(rows) == 2000 * sum(len(s) for s in EXPECTED_SETTINGS.values())
    first = rows[0]
    assert first[:3] == ["air_temperature", "253", "1"]
    assert all(math.isfinite(float(v)) for v in first[1:])
    distances = [int(r[2]) for r in rows[:2000]]
    assert distances == list(range(1, 2001))


def test_summary_tables(cli_out):
    text = (cli_out / "summary.md").read_text()
    assert "## Conclusions" in text and "## The thesis' figures" in text
    assert text.count("| holds |") == 10 and "| fails |" not in text
    for needle in ("~296 K", "~312 K", "~318 K", "RMS", "~800 m", "mm^3/km", "Archard", "n = "):
        assert needle in text


def test_physics_and_study_do_not_import_matplotlib():
    code = ("import sys, tyrewear_gym.physics, tyrewear_gym.studies.thesis, "
            "tyrewear_gym.studies.calibration; assert 'matplotlib' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_summary_rows_have_their_cells_despite_pipes_in_the_text(cli_out):
    # "|n - 1| <= 0.05" sits inside a cell: escaped, every row keeps its three or four cells.
    text = (cli_out / "summary.md").read_text()
    assert "\\|n - 1\\|" in text
    for line in text.splitlines():
        if line.startswith("| ") and not line.startswith("| Conclusion"):
            cells = re.split(r"(?<!\\)\|", line)[1:-1]
            assert len(cells) in (3, 4), line


@pytest.mark.parametrize("name", ["simulation", "experiments", "calibration", "conclusions",
                                  "report"])
def test_the_package_exports_every_public_name_of_its_modules(name):
    module = importlib.import_module(f"tyrewear_gym.studies.thesis.{name}")
    tree = ast.parse(inspect.getsource(module))
    own = [n for node in tree.body for n in (
        [node.name] if isinstance(node, (ast.FunctionDef, ast.ClassDef)) else
        [node.target.id] if isinstance(node, ast.AnnAssign) else
        [e.id for t in node.targets for e in (t.elts if isinstance(t, ast.Tuple) else [t])
         if isinstance(e, ast.Name)] if isinstance(node, ast.Assign) else [])
        if not n.startswith("_")
        # The calibration's own command line, python -m tyrewear_gym.studies.calibration.
        and (name, n) != ("calibration", "main")]
    assert own
    for n in own:
        assert n in thesis.__all__ and getattr(thesis, n) is getattr(module, n), n


@pytest.mark.parametrize("command", ["tyrewear_gym.studies.thesis",
                                     "tyrewear_gym.studies.calibration"])
def test_the_studies_run_as_commands(command):
    done = subprocess.run([sys.executable, "-m", command, "--help"], capture_output=True,
                          text=True, check=True)
    assert f"python -m {command}" in done.stdout
