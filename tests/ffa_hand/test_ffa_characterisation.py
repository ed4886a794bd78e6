"""The FFA characterisation analysis end to end (--quick): Fig. 8A bending, Fig. 8B single-FFA
pull, Fig. 8C-D hand pulls; its files, comparisons, roles and verdicts."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest
from analysis_runs import reproduce_quick, run_summary

NAME = "ffa-characterisation"


@pytest.fixture(scope="module")
def summary_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    session = reproduce_quick(tmp_path_factory, [NAME])
    return run_summary(session, NAME)


def _rows(summary: dict) -> dict[str, dict]:
    return {r["quantity"]: r for r in summary["comparisons"]}


def test_every_comparison_has_its_role_and_a_finite_value(summary_run) -> None:
    _, summary = summary_run
    assert summary["status"] == "ok"
    rows = _rows(summary)
    roles = {q: r["role"] for q, r in rows.items()}
    calibrated = [q for q, role in roles.items() if role == "calibrated"]
    held_out = [q for q, role in roles.items() if role == "held_out"]
    # 3 printed bending angles + the 6.05 N calibration point
    assert len(calibrated) == 4
    for p in (0, 75, 120):
        assert roles[f"bending angle at {p} kPa (Drake-settled chain)"] == "calibrated"
    assert roles["single-FFA maximum resistive grip force at 120 kPa"] == "calibrated"
    # the pull curve's shape, the three hand forces and the two hand orderings
    assert len(held_out) == 6
    for grip, d in (("horizontal", 50), ("horizontal", 75), ("vertical", 50)):
        assert roles[f"hand, {grip} grip, {d} mm: maximum resistive grip force"] == "held_out"
    for r in rows.values():
        assert r["measured"] is not None and math.isfinite(r["measured"])


def test_calibrated_points_agree_and_the_shape_disagrees(summary_run) -> None:
    _, summary = summary_run
    rows = _rows(summary)
    for p in (0, 75, 120):
        row = rows[f"bending angle at {p} kPa (Drake-settled chain)"]
        assert row["verdict"] == "agrees" and abs(row["deviation"]) < 0.05  # [deg]
    assert rows["single-FFA maximum resistive grip force at 120 kPa"]["verdict"] == "agrees"
    # the model saturates above ~75 kPa: F(60) / F(120) ~ 0.84, not < 0.5
    ratio = rows["single-FFA pull force ratio F(60 kPa) / F(120 kPa)"]
    assert ratio["verdict"] == "disagrees" and ratio["measured"] > 0.7


def test_hand_forces_and_orderings(summary_run) -> None:
    run_dir, summary = summary_run
    rows = _rows(summary)
    table = pd.read_csv(run_dir / "fig8cd_hand_pull.csv")
    assert len(table) == 3 and table.released.all()
    # every digit's chamber reached the 120 kPa regulated supply
    assert (table.chamber_min_kPa > 119.0).all() and (table.chamber_max_kPa < 121.0).all()
    for _, r in table.iterrows():
        q = f"hand, {r.grip} grip, {r.diameter_mm:.0f} mm: maximum resistive grip force"
        assert rows[q]["measured"] == pytest.approx(r.peak_force_N)
        assert rows[q]["tolerance"] == pytest.approx(r.paper_spread_N)
    # the model's verdict on the paper's ordering follows from its own numbers
    ordering = rows["hand force ratio vertical / horizontal grip, 50 mm"]
    v = table[table.grip == "vertical"].peak_force_N.iloc[0]
    h = table[(table.grip == "horizontal") & (table.diameter_mm == 50)].peak_force_N.iloc[0]
    assert ordering["measured"] == pytest.approx(v / h)
    assert ordering["verdict"] == ("agrees" if v >= h else "disagrees")


def test_files(summary_run) -> None:
    run_dir, summary = summary_run
    for fig in ("fig8a_bending.png", "fig8b_single_pull.png", "fig8cd_hand_pull.png"):
        assert (run_dir / fig).stat().st_size > 20_000
    bending = pd.read_csv(run_dir / "fig8a_bending.csv")
    assert list(bending.pressure_kPa) == [0, 30, 60, 75, 90, 120]
    assert (abs(bending.drake_deg - bending.model_deg) < 0.05).all()
    single = pd.read_csv(run_dir / "fig8b_single_pull.csv")
    assert list(single.pressure_reference_kPa) == [60, 120]
    assert any("--quick" in n for n in summary["notes"])
