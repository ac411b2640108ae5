"""The report layer shared by the studies and agents' evaluation (issue 10 item 2)."""

from __future__ import annotations

import ast
import csv
import math
from pathlib import Path

import numpy as np
import pytest

from tyrewear_gym.studies import report

ROOT = Path(__file__).resolve().parents[2]


def test_mean_std_cells():
    assert report.mean_std_cell(273.4, 1.26) == "273 ± 1"
    assert report.mean_std_cell(12.345, 0.5) == "12.35 ± 0.50"
    assert report.mean_std_cell(-150.0, 2.0) == "-150 ± 2"
    assert report.mean_std_cell(math.inf, 0.0) == "inf"
    assert report.mean_std_cell(math.nan, 0.0) == report.MISSING


def test_markdown_table_formats_and_escapes():
    cols = [report.Column("a", "A"), report.Column("b", "B [%]", "+.1f"),
            report.Column("c", "C")]
    text = report.markdown_table([{"a": "x|y", "b": 1.25, "c": True},
                                  {"a": "z", "b": math.nan, "c": False}], cols)
    assert text.splitlines() == ["| A | B [%] | C |", "|---|---|---|",
                                 "| x\\|y | +1.2 | yes |", "| z | - | no |"]


def test_column_csv_round_trips_and_refuses_a_mismatch(tmp_path):
    path = tmp_path / "t.csv"
    x, y = np.array([0.0, 1.5, 3.0]), np.array([1.0 / 3.0, 2.0, 1e-12])
    report.write_columns_csv(path, ("x_m", "y_s"), (x, y))
    data = np.genfromtxt(path, delimiter=",", names=True)
    assert data.dtype.names == ("x_m", "y_s")
    np.testing.assert_allclose(data["y_s"], y, rtol=1e-9)
    with pytest.raises(ValueError, match="2 names for 1 columns"):
        report.write_columns_csv(path, ("x_m", "y_s"), (x,))


def test_dict_csv_keeps_the_keys_order(tmp_path):
    path = tmp_path / "d.csv"
    report.write_csv(path, [{"b": 2, "a": 1, "extra": 3}], ["a", "b"])
    with open(path) as f:
        assert list(csv.reader(f)) == [["a", "b"], ["1", "2"]]


def test_new_figure_draws_without_pyplot(tmp_path):
    fig = report.new_figure((3.0, 2.0))
    fig.subplots().plot([0, 1], [1, 0])
    fig.savefig(tmp_path / "f.png")
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"
    assert fig.get_dpi() == report.FIGURE_DPI


def test_out_folder_is_made_and_a_file_refused(tmp_path, capsys):
    made = tmp_path / "a" / "b"
    assert report.study_main("prog", "d", lambda out: 7 if out.is_dir() else 1,
                             ["--out", str(made)]) == 7
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert "exists and is not a folder" in report.out_dir_problem(blocker)
    assert report.out_dir_problem(made) is None
    with pytest.raises(SystemExit):
        report.study_main("prog", "d", lambda out: 0, ["--out", str(blocker)])
    assert "exists and is not a folder" in capsys.readouterr().err
    parser = report.study_parser("prog", "d", out_default=tmp_path / "default")
    assert parser.parse_args([]).out == tmp_path / "default"


@pytest.mark.parametrize("study", ["validation.output", "speed_profile.report", "thesis.report"])
def test_a_study_refuses_an_unwritable_out_before_any_work(tmp_path, capsys, monkeypatch,
                                                           study):
    """Issue 29, item 12: a folder that cannot be written is refused at once, not after the
    study has run. The tests may run as root, whom permission bits do not stop: the write
    probe fails as a read-only folder or mount makes it fail."""
    import importlib

    from tyrewear_gym import outputs

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(outputs.tempfile, "mkstemp", refuse)
    module = importlib.import_module(f"tyrewear_gym.studies.{study}")
    argv = ["--out", str(tmp_path / "out")]
    if study.startswith("speed_profile"):
        argv += ["--route", "straight"]
    with pytest.raises(SystemExit) as exc:
        module.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "cannot be written (Permission denied)" in err
    assert not (tmp_path / "out").exists()


def _calls(path: Path) -> set[str]:
    """Dotted names of every call and import in ``path``."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Call):
            f = node.func
            parts = []
            while isinstance(f, ast.Attribute):
                parts.append(f.attr)
                f = f.value
            if isinstance(f, ast.Name):
                parts.append(f.id)
            names.add(".".join(reversed(parts)))
        elif isinstance(node, ast.ImportFrom):
            names.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
    return names


@pytest.mark.parametrize("module", ["agents/evaluation/outputs.py", "agents/evaluation/tables.py",
                                    "tyrewear_gym/studies/speed_profile/report.py",
                                    "tyrewear_gym/studies/validation/output.py",
                                    "tyrewear_gym/studies/_plotting.py"])
def test_writers_use_the_layer(module):
    calls = _calls(ROOT / module)
    own = {c for c in calls if c in {"csv.writer", "csv.DictWriter", "np.savetxt",
                                      "matplotlib.pyplot", "matplotlib.use",
                                      "matplotlib.figure.Figure",
                                      "matplotlib.backends.backend_agg.FigureCanvasAgg"}
           or c.startswith("plt.")}
    assert not own, f"{module} writes outside the report layer: {sorted(own)}"
