"""The grid-benchmark analysis end to end in --quick mode (001 §IV-A Fig. 7, 8, 10, eq. 6)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from workbench.core.cli import main

NAME = "softhandler-grid-benchmark"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("runs")
    assert main(["run", NAME, "--quick", "--out", str(out), "--no-progress"]) == 0
    (run_dir,) = (out / NAME).iterdir()
    return run_dir


def test_outputs_and_verdicts(run_dir: Path) -> None:
    for name in ("fig7_maps.png", "fig8_curves.png", "fig10_force_model.png"):
        assert (run_dir / name).stat().st_size > 20_000
    summary = json.loads((run_dir / "summary.json").read_text())
    rows = {r["quantity"]: r for r in summary["comparisons"]}
    assert all(r["role"] == "held_out" for r in rows.values())  # nothing calibrated on Fig. 7
    assert {"agrees", "disagrees", "shown"} >= {r["verdict"] for r in rows.values()}
    for robot in ("soft", "rigid"):
        assert f"{robot}: success averaged over spheres and displacements" in rows
    assert "eq. 6: how much faster the rigid robot must cycle" in rows
    table = pd.read_csv(run_dir / "fig7_table.csv")
    assert len(table) == 4  # 2 robots x {small light, big heavy}
    assert set(table.columns) >= {"success_pct_workbench", "success_pct_paper"}
    sweep = summary["sweeps"][0]
    assert sweep["trials"] == 36 and sweep["computed"] + sweep["resumed"] == 36


def test_trials_have_the_expected_physics(run_dir: Path) -> None:
    trials = pd.read_csv(run_dir / "trials.csv")
    centre = trials[(trials.dx == 0) & (trials.dy == 0)].set_index(["robot", "sphere"])
    # both robots grasp a centred sphere (001 Fig. 7: every map succeeds at the centre)
    assert centre.success.all()
    # lifting the big heavy sphere loads the sensor with about its weight (1.2 kg)
    for robot in ("soft", "rigid"):
        assert 10.0 < centre.loc[(robot, "big-heavy"), "peak_force"] < 17.0
    # the soft robot grasps the big heavy sphere at least as often (001 §IV-A.5)
    big = trials[trials.sphere == "big-heavy"].groupby("robot").success.mean()
    assert big["soft"] >= big["rigid"]
