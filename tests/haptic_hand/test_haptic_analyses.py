"""Haptic-hand analyses end to end (--quick): Fig. 4 / 6 / 7 calibration, Fig. 9 / 10 tracking."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from analysis_runs import reproduce_quick, run_summary

NAMES = ("haptic-hand-calibration", "haptic-hand-force-tracking")


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return reproduce_quick(tmp_path_factory, NAMES)


_run = run_summary


def test_calibration(session: Path) -> None:
    run_dir, summary = _run(session, "haptic-hand-calibration")
    rows = {r["quantity"]: r for r in summary["comparisons"]}
    for name in "abc":
        row = rows[f"eq. 4 coefficient {name} fitted to simulated weights"]
        assert row["role"] == "calibrated" and row["verdict"] == "agrees"
    ratio = rows["network / linear-model test RMSE (the relation is not tau = K I)"]
    assert ratio["verdict"] == "agrees" and ratio["measured"] < 0.9
    assert 0.0 < summary["metrics"]["network test RMSE [A]"] < 0.15
    for fig in ("fig4_calibration.png", "fig6_lever_data.png", "fig7_network.png"):
        assert (run_dir / fig).stat().st_size > 10_000


def test_force_tracking(session: Path) -> None:
    run_dir, summary = _run(session, "haptic-hand-force-tracking")
    rows = {r["quantity"]: r for r in summary["comparisons"]}
    for reference in ("3.6", "4"):
        assert rows[f"{reference} N: rise time (10-90 %) with the network"]["verdict"] == "agrees"
        assert abs(rows[f"{reference} N: steady-state error with the network"]["measured"]) < 0.3
    table = pd.read_csv(run_dir / "force_tracking.csv")
    with_net = table[table.network]
    assert (with_net.rms_error_N < 0.3).all()
    # the PID alone with the paper's gains does not leave the sensor's 2 N dead zone
    assert (table[~table.network].steady_state_error_N < -3.0).all()
