"""FROG holding-force rig (004 §III-A) and fragile-object lift (004 §III-C): the pull fixture,
the 250 N limit, determinism, the free release, the prism mesh, the analyses, bad input."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from pydrake.geometry import Convex
from pydrake.multibody.tree import CalcSpatialInertia
from pydrake.systems.analysis import Simulator

from workbench.core.cli import main as cli_main
from workbench.devices.frog.diagram import (
    FrogConfig,
    FrogFixture,
    PullTester,
    build_frog_diagram,
    placement_height,
)
from workbench.devices.frog.rigs.pull_tester import (
    lift_test,
    object_by_name,
    pull_test,
    seeded_placement,
)
from workbench.physics.object_meshes import prism_obj_text, prism_path, prism_unit_inertia
from workbench.physics.objects import ObjectSpec

G = 9.81


# --- the prism mesh ---------------------------------------------------------------------------


def test_committed_prism_mesh_is_up_to_date() -> None:
    assert prism_path().read_text() == prism_obj_text(), (
        "urdf/objects/prism_unit.obj is stale: run `python -m workbench.physics.object_meshes`."
    )


def test_prism_mesh_volume_and_inertia_match_the_formula() -> None:
    a, h, density = 0.07, 0.10, 1000.0
    inertia = CalcSpatialInertia(Convex(prism_path(), np.array([a, a, h])), density)
    volume = math.sqrt(3) / 4 * a**2 * h
    assert inertia.get_mass() == pytest.approx(density * volume, rel=1e-9)
    np.testing.assert_allclose(inertia.get_com(), 0.0, atol=1e-12)
    unit = inertia.CalcRotationalInertia().CopyToFullMatrix3() / inertia.get_mass()
    np.testing.assert_allclose(np.diag(unit), prism_unit_inertia(a, h), rtol=1e-9)
    np.testing.assert_allclose(unit - np.diag(np.diag(unit)), 0.0, atol=1e-12)


# --- the pull fixture -------------------------------------------------------------------------

LIGHT = ObjectSpec(name="ball", shape="sphere", size=(0.07,), mass=0.05, friction=0.5)


def test_crosshead_tracks_its_trajectory_and_reads_the_weight_without_contact() -> None:
    """Object above the open gripper (no contact): the load cell reads m g at rest and while
    moving at constant speed; the crosshead follows x_d = v (t - t0) within Kp-lag."""
    speed, start = 0.02, 0.3
    config = FrogConfig(f_max=1.0)
    fixture = FrogFixture(
        LIGHT, position=(0.0, 0.0, 0.25), mount="pull", pull=PullTester(speed=speed, start=start)
    )
    frog = build_frog_diagram(config, fixture)
    assert frog.port("pull_tester.force").size() == 1
    simulator = Simulator(frog.diagram)
    simulator.Initialize()
    context = simulator.get_context()
    simulator.AdvanceTo(start)
    assert frog.port("pull_tester.force").Eval(context)[0] == pytest.approx(
        LIGHT.mass * G, rel=1e-3
    )
    simulator.AdvanceTo(1.0)
    x = frog.plant.GetPositions(frog.plant.GetMyContextFromRoot(context))[
        frog.object_position_indices()[0]
    ]
    # within ~one step of travel (the discrete plant samples x_d at the step start)
    assert x == pytest.approx(speed * (1.0 - start), abs=2 * speed * config.time_step)
    assert frog.port("pull_tester.force").Eval(context)[0] == pytest.approx(
        LIGHT.mass * G, rel=1e-3
    )
    assert float(frog.port("frog.finger_contact_force").Eval(context).sum()) == 0.0


@pytest.fixture(scope="module")
def hard_pull():
    return pull_test(object_by_name("cylinder_70mm"), "hard", speed=20e-3, seed=3)


def test_hard_pull_force_rises_then_falls_as_the_object_slips_out(hard_pull) -> None:
    r = hard_pull
    assert r.left_gripper and not r.limit_reached
    assert r.touching_before_pull["proximal"] == (True,) * 5  # proximal + distal ("both")
    assert 40.0 < r.peak_force < 90.0  # 004 §III-A: ~65 N
    assert r.extension_at_peak < 5e-3  # peak at the start: friction saturated by the closing
    assert r.force[-1] < 0.05 * r.peak_force  # the object has left: only fixture dynamics
    assert r.extension[-1] > 0.03
    assert np.all(np.diff(r.time) > 0)


def test_same_seed_same_result_other_seed_other_placement(hard_pull) -> None:
    again = pull_test(object_by_name("cylinder_70mm"), "hard", speed=20e-3, seed=3)
    np.testing.assert_array_equal(again.force, hard_pull.force)
    assert again.peak_force == hard_pull.peak_force
    assert seeded_placement(3) == seeded_placement(3) != seeded_placement(4)
    dx, dy, yaw = seeded_placement(4)
    assert abs(dx) <= 1e-3 and abs(dy) <= 1e-3 and abs(yaw) <= math.radians(5)


def test_force_limit_stops_the_test() -> None:
    r = pull_test(object_by_name("cylinder_70mm"), "hard", speed=20e-3, seed=0, force_limit=30.0)
    assert r.limit_reached and not r.left_gripper
    assert r.peak_force > 30.0
    assert r.extension[-1] < 2e-3  # stopped right away (the grasp holds ~60 N)


def test_placement_is_just_above_the_palm_for_small_objects() -> None:
    obj = object_by_name("cylinder_40mm")
    z = placement_height(obj)
    # palm top at 15 mm; the 2 mm clearance sets the bottom at 17 mm (004 §III-A "just before")
    assert z - obj.height / 2 == pytest.approx(0.017, abs=1e-4)
    big = object_by_name("cylinder_100mm")
    assert placement_height(big) - big.height / 2 > 0.03  # stopped by the leaning fingers


# --- the free release -------------------------------------------------------------------------


def test_soft_grasp_lifts_a_light_object_and_drops_a_heavy_one() -> None:
    light = dataclasses.replace(LIGHT, mass=0.02)
    held = lift_test(light, "soft", seed=0)
    assert held.lifted and abs(held.drop) < 1e-3
    assert held.peak_contact_force < 10.0  # soft: a few newtons in total
    heavy = dataclasses.replace(LIGHT, mass=0.5)
    dropped = lift_test(heavy, "soft", seed=0, hold_time=0.5)
    assert not dropped.lifted and dropped.drop > 5e-3


# --- analyses in quick mode -------------------------------------------------------------------


def _summary(tmp_path: Path, name: str) -> dict:
    assert cli_main(["run", name, "--quick", "--out", str(tmp_path), "--no-progress"]) == 0
    (run_dir,) = (tmp_path / name).iterdir()
    return json.loads((run_dir / "summary.json").read_text())


def test_fragile_analysis_quick(tmp_path: Path) -> None:
    summary = _summary(tmp_path, "frog-fragile-objects")
    assert summary["status"] == "ok"
    by = {c["quantity"]: c for c in summary["comparisons"]}
    for name in ("paper_flower", "paper_ball", "potato_chip", "play_doh_ball"):
        soft = by[f"{name}: peak total contact force, soft (undamaged)"]
        hard = by[f"{name}: peak total contact force, hard (crushed)"]
        assert soft["verdict"] == "agrees" and soft["measured"] < 8.0
        assert hard["verdict"] == "agrees" and hard["measured"] > 40.0
    assert by["paper_flower: lifted by the soft grasp (fraction of trials)"]["measured"] == 1.0


def test_holding_analysis_quick(tmp_path: Path) -> None:
    summary = _summary(tmp_path, "frog-holding-force")
    assert summary["status"] == "ok"
    by = {c["quantity"]: c for c in summary["comparisons"]}
    cyl = by["peak holding force, 70 mm cylinder, hard"]
    assert cyl["verdict"] == "agrees" and cyl["measured"] == pytest.approx(65.0, abs=10.0)
    assert by["peak holding force, 70 mm sphere, hard"]["verdict"] == "disagrees"
    regrasp = [c for c in summary["comparisons"] if c["quantity"].startswith("regrasp")]
    assert len(regrasp) == 1 and regrasp[0]["verdict"] in ("agrees", "disagrees")
    assert summary["metrics"]["speed_convergence_max_change"] < 0.05
    files = {f["file"] for f in summary["figures"]} | {t["file"] for t in summary["tables"]}
    assert {"holding_force_curves.png", "peak_holding_force.png", "regrasp.csv"} <= files


# --- bad input --------------------------------------------------------------------------------


def test_bad_inputs_are_rejected() -> None:
    obj = object_by_name("cylinder_70mm")
    with pytest.raises(ValueError, match=r"speed = -0\.001 m/s"):
        pull_test(obj, "hard", speed=-1e-3)
    with pytest.raises(ValueError, match="mode = 'medium' is unknown"):
        pull_test(obj, "medium")
    with pytest.raises(ValueError, match=r"grasp range \[38, 130\] mm"):
        pull_test(dataclasses.replace(obj, size=(0.2, 0.1)), "hard")
    with pytest.raises(ValueError, match="unknown object 'anvil'"):
        object_by_name("anvil")
    with pytest.raises(ValueError, match=r"FrogFixture\.mount = 'glue' is unknown"):
        FrogFixture(obj, mount="glue")
    with pytest.raises(ValueError, match="mount = 'pull' needs a grasp_object"):
        FrogFixture(mount="pull")
    with pytest.raises(ValueError, match=r"PullTester.speed = 0.6 m/s is outside .*\(0, 0.5\]"):
        PullTester(speed=0.6)
    with pytest.raises(ValueError, match=r"PullTester.start = -1.0 s is outside"):
        PullTester(start=-1.0)
    with pytest.raises(ValueError, match=r"PullTester.damping = -1.0 N s/m is outside"):
        PullTester(damping=-1.0)
    with pytest.raises(ValueError, match="seed"):
        seeded_placement(-1)
