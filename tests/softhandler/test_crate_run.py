"""Crate emptying of 001 §V (Experiment 1): crate cell, reachability, cycle outcomes."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from workbench.devices.softdelta import kinematics as kin
from workbench.devices.softhandler.crate_diagram import (
    build_crate_cell,
    crate_lift,
    finger_reach,
    fingertip_offset,
    grasp_platform_height,
    is_well_conditioned,
)
from workbench.devices.softhandler.diagram import SoftHandlerConfig
from workbench.devices.softhandler.params.crate import CrateGeometry
from workbench.devices.softhandler.rigs.crate_outcomes import SUCCESS
from workbench.devices.softhandler.rigs.crate_run import (
    APPROACH_DEPTH,
    TRANSFER_PLATFORM_Z,
    WALL_CLEARANCE,
    CycleTiming,
    plan_cycle,
    run_crate,
)
from workbench.devices.softhandler.rigs.crate_scene import Apple

GEOMETRY = CrateGeometry()
FLOOR = GEOMETRY.floor_z


def _apple(x: float, y: float, d: float = 0.085, m: float = 0.24) -> Apple:
    """An apple resting on the pick crate floor at (x, y) [m] (crate frame C)."""
    return Apple(np.array([x, y, FLOOR + d / 2]), d, m)


@functools.lru_cache(maxsize=1)
def _single_run():
    return run_crate(1, seed=3, max_cycles=2, apples=[_apple(0.0, -0.15)])


def test_grasp_height_is_reachable_over_the_disc_and_not_deeper() -> None:
    config = SoftHandlerConfig().delta_config()
    g = config.geometry
    z = grasp_platform_height(g, GEOMETRY.workspace_radius)
    phi = np.linspace(0, 2 * np.pi, 72, endpoint=False)
    rim = np.column_stack([0.3 * np.cos(phi), 0.3 * np.sin(phi), np.full(72, z)])
    assert is_well_conditioned(rim, g)
    assert not is_well_conditioned(rim - [0.0, 0.0, 1e-3], g)
    # the grid-benchmark grasp pose (q_i = -0.2443 rad, p_z = -0.727 m) is deeper: not reachable
    # at the rim, so the crates must be lifted
    assert z > kin.forward(np.full(3, -0.2443), g)[2] + 0.02


def test_crate_lift_puts_the_floor_clearance_below_the_fingertips() -> None:
    handler = SoftHandlerConfig()
    delta = handler.delta_config()
    clearance = handler.cell.fingertip_clearance
    lift, z = crate_lift(delta, handler.gripper, GEOMETRY, clearance)
    tip_w = delta.geometry.base_height + z - fingertip_offset(handler.gripper)
    assert lift > 0.05  # the crates on the frame bottom are out of reach
    assert tip_w - (lift + FLOOR) == pytest.approx(clearance, abs=1e-12)


def test_cell_places_apples_on_the_lifted_floor() -> None:
    apples = [_apple(0.0, -0.15), _apple(0.1, -0.2, d=0.09, m=0.27)]
    cell = build_crate_cell(None, apples, GEOMETRY)
    ctx = cell.diagram.CreateDefaultContext()
    p = cell.apple_positions(ctx)
    np.testing.assert_allclose(p[:, 2], cell.floor_w + np.array([0.0425, 0.045]), atol=1e-12)
    np.testing.assert_allclose(p[:, :2], [[0.0, -0.15], [0.1, -0.2]], atol=1e-12)
    logged = cell.diagram.GetOutputPort("softhandler.apple_positions").Eval(ctx)
    np.testing.assert_allclose(logged, p.ravel(), atol=1e-12)
    assert cell.plant.GetBodyByName("apple_1").default_mass() == pytest.approx(0.27)
    with pytest.raises(ValueError, match="soft"):
        build_crate_cell(SoftHandlerConfig(robot="rigid"), apples, GEOMETRY)


def test_plan_reaches_the_planned_poses_and_keeps_off_the_walls() -> None:
    cell = build_crate_cell(None, [_apple(0.0, -0.15)], GEOMETRY)
    g = cell.delta.config.geometry
    timing = CycleTiming()
    start = kin.forward(np.full(3, 0.7854), g)
    top = cell.floor_w + 0.09  # a 90 mm apple
    plan = plan_cycle(cell, np.array([0.05, -0.15, top]), start, 2.0, timing, (0.0, 0.2), 0.0)
    assert plan.t_end - plan.t_start == pytest.approx(timing.total) == pytest.approx(10.0)
    q = plan.reference.value(plan.close_start)[:, 0]
    np.testing.assert_allclose(kin.forward(q, g), plan.grasp, atol=1e-9)
    tip = g.base_height + plan.grasp[2] - fingertip_offset(cell.config.gripper)
    assert tip == pytest.approx(top - APPROACH_DEPTH, abs=1e-12)
    assert plan.above[2] == TRANSFER_PLATFORM_Z
    np.testing.assert_allclose(plan.grasp[:2], [0.05, -0.15])
    np.testing.assert_allclose(
        kin.forward(plan.reference.value(plan.t_end)[:, 0], g), plan.end, atol=1e-9
    )
    s_closed = cell.config.gripper.winding_for(1.2)
    assert plan.spool.value(plan.release_start)[0, 0] == pytest.approx(s_closed)
    assert plan.spool.value(plan.t_end + 1.0)[0, 0] == pytest.approx(0.0)
    # a frame next to the separating wall: the gripper axis keeps the fingers inside
    near = plan_cycle(cell, np.array([0.0, -0.03, top]), start, 0.0, timing, (0.0, 0.2), 0.0)
    wall = GEOMETRY.inner_bounds("pick")[3]
    assert near.grasp[1] == pytest.approx(wall - finger_reach(cell.config.gripper) - WALL_CLEARANCE)
    # a low frame: the fingertips stop above the floor
    low = plan_cycle(
        cell, np.array([0.0, -0.15, cell.floor_w + 0.03]), start, 0.0, timing, (0.0, 0.2), 0.0
    )
    tip = g.base_height + low.grasp[2] - fingertip_offset(cell.config.gripper)
    assert tip == pytest.approx(cell.floor_w + cell.config.cell.fingertip_clearance)


def test_single_apple_is_moved_into_the_place_crate() -> None:
    result = _single_run()
    assert result.classifications == (SUCCESS,)
    assert result.stop_reason == "empty"
    assert result.summary.success_rate == 1.0 and result.summary.cycles_per_item == 1.0
    x0, x1, y0, y1 = GEOMETRY.inner_bounds("place")
    p = result.cycles[0].positions_end[0]
    assert x0 < p[0] < x1 and y0 < p[1] < y1
    assert p[2] == pytest.approx(result.lift + FLOOR + 0.0425, abs=2e-3)  # resting on the floor
    # it was carried over the rims: at least 0.1 m above the rim of the crates at some time
    z = result.apple_positions[:, 0, 2]
    assert z.max() > result.lift + GEOMETRY.height + 0.05
    assert result.sim_time == pytest.approx(10.0)
    assert result.remaining_ids == ()


def test_apple_out_of_reach_is_reported() -> None:
    # the far corner of the pick crate: 0.44 m from the robot axis
    _, x1, y0, _ = GEOMETRY.inner_bounds("pick")
    corner = _apple(x1 - 0.045, y0 + 0.045)
    result = run_crate(1, seed=0, max_cycles=2, apples=[corner])
    assert result.stop_reason == "unreachable"
    assert result.cycles == ()
    assert result.unreachable_ids == (0,)
    assert result.remaining_ids == (0,)


def test_same_seed_same_outcomes() -> None:
    apples = [_apple(0.0, -0.15)]
    first = _single_run()
    again = run_crate(1, seed=3, max_cycles=2, apples=apples)
    assert again.classifications == first.classifications
    np.testing.assert_array_equal(again.apple_positions, first.apple_positions)
    np.testing.assert_array_equal(
        again.cycles[0].outcome.target.position, first.cycles[0].outcome.target.position
    )


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_apples": 0}, "n_apples"),
        ({"n_apples": -3}, "n_apples"),
        ({"n_apples": 1, "max_cycles": 0}, "max_cycles"),
        ({"n_apples": 1, "max_cycles": -1}, "max_cycles"),
        ({"n_apples": 2, "apples": [_apple(0.0, -0.15)]}, "n_apples"),
    ],
)
def test_bad_inputs_raise(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        run_crate(**kwargs)


def test_quick_analysis_writes_its_files(tmp_path) -> None:
    import json

    import pandas as pd

    from workbench.core.cli import main

    assert (
        main(["run", "softhandler-crate", "--quick", "--out", str(tmp_path), "--no-progress"]) == 0
    )
    (run_dir,) = (tmp_path / "softhandler-crate").iterdir()
    summary = json.loads((run_dir / "summary.json").read_text())
    rows = {r["quantity"]: r for r in summary["comparisons"]}
    assert rows["grasping success rate"]["paper"] == 0.83
    assert rows["grasping success rate"]["role"] == "held_out"
    assert 0.0 <= rows["grasping success rate"]["measured"] <= 1.0
    cycles = pd.read_csv(run_dir / "cycles.csv")
    assert 1 <= len(cycles) <= 4
    assert set(cycles["outcome"]) <= {"success", "miss", "slip", "double"}
    assert rows["time to empty the crate (simulated)"]["measured"] == 10.0 * len(cycles)
    assert (run_dir / "crate_run.png").stat().st_size > 20_000
