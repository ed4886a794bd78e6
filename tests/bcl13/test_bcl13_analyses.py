"""BCL-13 analyses end to end (--quick): Fig. 8 filter, Fig. 9 tracking, Fig. 7 success map,
grasps; their files, comparisons and key values."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from analysis_runs import reproduce_quick, run_summary

NAMES = ("bcl13-kalman-filter", "bcl13-finger-tracking", "bcl13-tracking-success", "bcl13-grasps")


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return reproduce_quick(tmp_path_factory, NAMES)


_run = run_summary


def test_kalman_filter(session: Path) -> None:
    run_dir, summary = _run(session, "bcl13-kalman-filter")
    m = summary["metrics"]
    # the filter keeps about the white-noise share of the tracker's jitter (theory ~0.50)
    kept = m["jitter variance kept (still frames)"]
    assert abs(kept - m["steady-state white-noise variance gain sum h_k^2"]) < 0.1
    assert (
        m["tracked RMS error vs the true angle, filtered [deg]"]
        < m["tracked RMS error vs the true angle, raw [deg]"]
    )
    assert m["lag of the filtered angle behind the true angle [ms]"] <= 20.0
    sweep = pd.read_csv(run_dir / "sigma2_sweep.csv")
    assert sweep.lag_s.is_monotonic_decreasing  # more process noise, less lag
    assert (run_dir / "fig8_kalman_filter.png").stat().st_size > 20_000


def test_finger_tracking(session: Path) -> None:
    run_dir, summary = _run(session, "bcl13-finger-tracking")
    rows = {r["quantity"]: r for r in summary["comparisons"]}
    assert rows["peak chamber pressure over the run"]["verdict"] == "agrees"
    table = pd.read_csv(run_dir / "joint_tracking.csv")
    assert len(table) == 13
    assert (table.tracking_rms_deg < 10.0).all()
    assert table.lag_s.dropna().between(0.0, 0.3).all()
    assert (table.inlet_openings > 0).all()
    for fig in ("fig9_finger_tracking.png", "pressure_and_valves.png"):
        assert (run_dir / fig).stat().st_size > 20_000


def test_tracking_success(session: Path) -> None:
    run_dir, summary = _run(session, "bcl13-tracking-success")
    rows = {r["quantity"]: r for r in summary["comparisons"]}
    best = rows["best-region success, individual finger motion (index-middle, right hand)"]
    assert best["verdict"] == "agrees" and best["role"] == "calibrated"
    m = summary["metrics"]
    assert m["(b) left hand: mean success x < 0"] > m["(b) left hand: mean success x > 0"] + 0.3
    table = pd.read_csv(run_dir / "tracking_success.csv")
    assert table[table.panel == "d"].success.max() < 0.5


def test_grasps_report_the_disagreement(session: Path) -> None:
    run_dir, summary = _run(session, "bcl13-grasps")
    rows = {r["quantity"]: r for r in summary["comparisons"]}
    bottle = rows["700 g water bottle held by the fist"]
    table = pd.read_csv(run_dir / "grasps.csv")
    assert set(table.object) >= {"mango", "water bottle"}
    # the comparison reports the measured held fraction, and its verdict follows from it
    held = 100.0 * table[table.object == "water bottle"].held.mean()
    assert bottle["measured"] == held
    assert bottle["verdict"] == ("agrees" if held == 100.0 else "disagrees")
    # the fist does not drop the 700 g bottle: it holds or slides slowly along the palm
    # (measured 17.6 mm in the 1.5 s hold: beyond the 10 mm "held" limit, far from a fall)
    bottle_slip = table[table.object == "water bottle"].slip_m
    assert (bottle_slip < 0.05).all()
    assert table[["hand_force_x_N", "hand_force_y_N", "hand_force_z_N"]].notna().all().all()
    assert (run_dir / "grasps.png").stat().st_size > 20_000
