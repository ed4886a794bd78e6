"""The FROG grasp-modes analysis end to end: comparisons, Meshcat recordings, report links."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from workbench.core.cli import main

NAME = "frog-grasp-modes"


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("runs")
    assert main(["reproduce", "--quick", "--only", NAME, "--out", str(out), "--no-progress"]) == 0
    (session,) = (out / "reproduce").iterdir()
    return session


def test_comparisons_and_values(session: Path) -> None:
    (run_dir,) = (session / NAME).iterdir()
    summary = json.loads((run_dir / "summary.json").read_text())
    rows = {r["quantity"]: r for r in summary["comparisons"]}
    f_nc = rows["no-contact closing: peak tension f_nc (Fig. 4b)"]
    assert f_nc["role"] == "calibrated" and f_nc["measured"] == pytest.approx(3.0, rel=0.02)
    hard = rows["hard grasp, 70 mm sphere: total distal contact force"]
    # below the planar 70-83 N range: the flexures take part of the cable torque (004 §II-E)
    assert hard["verdict"] == "disagrees" and 50.0 < hard["measured"] < 70.0
    assert summary["metrics"]["hard_vs_corrected_planar_rel"] == pytest.approx(0.0, abs=0.03)
    assert rows["hard grasp: cable tension at the motor"]["verdict"] == "agrees"
    soft = rows["soft grasp: per-finger distal contact force"]
    assert 0.3 < soft["measured"] < 2.0


def test_recordings_are_attached_and_linked(session: Path) -> None:
    (run_dir,) = (session / NAME).iterdir()
    report = (session / "report.html").read_text()
    for name in ("hard_grasp.html", "soft_grasp.html"):
        page = run_dir / name
        assert page.stat().st_size > 100_000 and "meshcat" in page.read_text()[:200_000].lower()
        href = f"{NAME}/{run_dir.name}/{name}"
        assert f"href='{href}'" in report and (session / href).is_file()
