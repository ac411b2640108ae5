"""What the validation writes: ``validation.csv``, ``summary.md`` and its figures."""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tyrewear_gym.physics import WearLaw
from tyrewear_gym.physics.constants import KMH_PER_MS
from tyrewear_gym.vehicle import WHEEL_LABELS

from ..report import Column, markdown_table, new_figure, study_main, write_csv
from . import anchors as an
from .study import (
    CONSTANT_SPEEDS_KMH,
    CORNERING_ACCELS,
    CORNERING_SPEED_KMH,
    ROUTE_DRIVERS,
    ROUTES,
    Figure,
    Validation,
    log_ratio_rms,
    validate,
)

CSV_KEYS: tuple[str, ...] = ("figure", "description", "law", "model", "anchor", "low", "high",
                             "unit", "ratio", "in_band", "gate", "within_target", "derived",
                             "sources")
FIGURE_COLUMNS: tuple[Column, ...] = (
    Column("description", "figure"), Column("model", "model"), Column("anchor", "anchor"),
    Column("band", "band"), Column("unit", "unit"), Column("ratio", "ratio", ".2f"),
    Column("status", "status"), Column("sources", "source"),
)
DRIVE_COLUMNS: tuple[Column, ...] = (
    Column("drive", "drive"), Column("km", "km", ".2f"), Column("kmh", "mean km/h", ".0f"),
    Column("ax", "RMS a_x [m/s^2]", ".2f"), Column("ay", "RMS a_y [m/s^2]", ".2f"),
    Column("mg_km", "mg/km per car", ".1f"),
    *(Column(label.lower(), label, ".1f") for label in WHEEL_LABELS),
    Column("tread", "peak tread rise [K]", ".1f"),
    Column("carcass", "carcass rise at end [K]", ".1f"),
)


def _status(f: Figure) -> str:
    if not f.anchor.gate:
        return "cross-check"
    if not f.in_band:
        return "OUT OF BAND"
    if f.anchor.low > 0 and not an.within_factor(f.ratio, an.TARGET_FACTOR):
        return "in band (outside 1.5x)"
    return "in band"


def _md_row(f: Figure) -> dict[str, object]:
    a = f.anchor
    band = f"<= {a.high:.3g}" if a.low == 0 else f"{a.low:.3g}-{a.high:.3g}"
    return {**f.row(), "band": band, "status": _status(f)}


def drive_rows(v: Validation, law: WearLaw) -> list[dict[str, object]]:
    res = v.laws[law]
    rows = []
    for name, r in res.drives.items():
        if name.startswith("coast"):
            continue
        rows.append({"drive": name, "km": r.km, "kmh": r.mean_speed * KMH_PER_MS,
                     "ax": r.longitudinal_accel_rms, "ay": r.lateral_accel_rms,
                     "mg_km": r.mg_per_km,
                     **{label.lower(): x
                        for label, x in zip(WHEEL_LABELS, r.mg_per_km_per_tyre, strict=True)},
                     "tread": r.tread_peak_K - r.air_temperature,
                     "carcass": r.carcass_end_K - r.air_temperature})
    return rows


def summary(v: Validation, seconds: float) -> str:
    """The Markdown summary: calibration, the figures of both laws, the drives, the sources."""
    energy, archard = WearLaw.FRICTIONAL_ENERGY, WearLaw.ARCHARD
    lines = [
        "# Validation of the default tyre on real-world drives",
        "",
        "Made by `python -m tyrewear_gym.studies.validation --out DIR` "
        f"({seconds:.0f} s). Each wear law's one coefficient is calibrated on the ADAC mix "
        f"(60 % country road, 40 % motorway, mean of the gentle and brisk drivers) at the ADAC "
        f"median of {an.ADAC_MEDIAN_MG_PER_KM:g} mg/km per car; every other figure is a check.",
        "",
        "## Calibration",
        "",
    ]
    for law, res in v.laws.items():
        lines.append(f"- {law.name.lower()}: coefficient {res.coefficient:.4g} "
                     f"({res.factor:.3g} x the preset's); RMS log ratio of its wear figures "
                     f"{log_ratio_rms(v.wear[law]):.3f}")
    lines += ["", f"The figures prefer the **{v.preferred.name.lower()}** law; the default "
              f"tyre uses **{v.default.name.lower()}**.", ""]
    for law in (energy, archard):
        title = "default" if law is v.default else "for comparison"
        lines += [f"## Wear, {law.name.lower()} law ({title})", "",
                  markdown_table([_md_row(f) for f in v.wear[law]], FIGURE_COLUMNS), ""]
    lines += ["## Heat, pressure, rolling resistance, coast-down", "",
              markdown_table([_md_row(f) for f in v.other], FIGURE_COLUMNS), "",
              f"## The drives ({v.default.name.lower()} law, calibrated; mg/km per tyre FL, "
              "FR, RL, RR)", "",
              markdown_table(drive_rows(v, v.default), DRIVE_COLUMNS), "",
              "## Sources", ""]
    lines += [f"- **{k}**: {text}" for k, text in an.SOURCES.items()]
    failures = v.failures()
    lines += ["", f"**{len(failures)} figure(s) out of band**" + (
        ": " + ", ".join(f.key for f in failures) if failures else "."), ""]
    return "\n".join(lines)


#: Size of the validation's figures, inches.
FIGURE_SIZE_IN: tuple[float, float] = (11.0, 4.5)


def _plot(v: Validation, out: Path) -> list[Path]:
    paths = []
    fig = new_figure(FIGURE_SIZE_IN)
    ax = fig.subplots()
    names = [f"{r}_{d}" for r in ROUTES for d in ROUTE_DRIVERS]
    figs = {f.key: f for f in v.wear[v.default]}
    x = np.arange(len(names))
    for k, (law, res) in enumerate(v.laws.items()):
        ax.bar(x + (k - 0.5) * 0.38, [res.mg_per_km(n) for n in names], 0.38,
               label=f"{law.name.lower()} law")
    lo = [figs[n].anchor.low for n in names]
    hi = [figs[n].anchor.high for n in names]
    mid = [figs[n].anchor.value for n in names]
    ax.errorbar(x, mid, yerr=[np.subtract(mid, lo), np.subtract(hi, mid)], fmt="k_",
                capsize=4, label="anchor and band")
    ax.set_xticks(x, names, rotation=30, ha="right")
    ax.set_ylabel("wear, mg/km per car")
    ax.set_yscale("log")
    ax.legend()
    paths.append(out / "wear_by_drive.png")
    fig.savefig(paths[-1])

    fig = new_figure(FIGURE_SIZE_IN)
    left, right = fig.subplots(1, 2)
    res = v.laws[v.default]
    for speed in CONSTANT_SPEEDS_KMH:
        r = res.drives[f"constant_{speed:g}"]
        t = r.trace["time_s"] / 60.0
        left.plot(t, r.trace["carcass_K"] - r.air_temperature, label=f"{speed:g} km/h carcass")
        left.plot(t, r.trace["tread_K"] - r.air_temperature, ":", label=f"{speed:g} km/h tread")
    left.set_xlabel("time, min")
    left.set_ylabel("rise above the air, K")
    left.legend(fontsize=7)
    for law, lres in v.laws.items():
        base = lres.mg_per_km(f"constant_{CORNERING_SPEED_KMH:g}")
        excess = [lres.mg_per_km(f"cornering_{a:g}") - base for a in CORNERING_ACCELS]
        right.loglog(CORNERING_ACCELS, excess, "o-", label=f"{law.name.lower()} law")
    a = np.array(CORNERING_ACCELS)
    ref = v.laws[v.default]
    first = ref.mg_per_km("cornering_1") - ref.mg_per_km(f"constant_{CORNERING_SPEED_KMH:g}")
    right.loglog(a, first * a**2, "k--", label="a_y^2 (DSN)")
    right.set_xlabel("lateral acceleration, m/s^2")
    right.set_ylabel("wear above straight driving, mg/km per car")
    right.legend(fontsize=7)
    paths.append(out / "thermal_and_cornering.png")
    fig.savefig(paths[-1])
    return paths


def write(v: Validation, out: Path, seconds: float) -> list[Path]:
    """Write the study's files into ``out``; returns their paths."""
    rows = [f.row() for law in v.laws for f in v.wear[law]] + [f.row() for f in v.other]
    write_csv(out / "validation.csv", rows, CSV_KEYS)
    (out / "summary.md").write_text(summary(v, seconds))
    return [out / "validation.csv", out / "summary.md", *_plot(v, out)]


def run(out: Path) -> int:
    start = time.perf_counter()
    v = validate()
    paths = write(v, out, time.perf_counter() - start)
    print(summary(v, time.perf_counter() - start))
    print("\nwrote " + ", ".join(str(p) for p in paths))
    return 1 if v.failures() else 0


def main(argv: Sequence[str] | None = None) -> int:
    return study_main("python -m tyrewear_gym.studies.validation",
                      __doc__.split("\n")[0], run, argv)
