"""Five-FFA hand (000): parameters, the model file against its generator, its fingers, mass,
frame convention, actuators, rest-pose self-collision and the scene."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from workbench.core.models import build_scene, check_model_file, make_parser, package_url
from workbench.core.paths import model_dir
from workbench.devices.ffa_hand.model import (
    actuator_names,
    ffa_hand_urdf,
    finger_tip_frames,
    joint_names,
    link_names,
)
from workbench.devices.ffa_hand.params.hand import DIGITS, FFAHandParams

P = FFAHandParams()
URDF = model_dir() / "ffa_hand" / "ffa_hand.urdf"
SCENE = model_dir() / "ffa_hand" / "scene.dmd.yaml"
L_SEG = P.ffa.fold_base  # [m] 25 mm fold base
SEGMENTS = {"thumb": 4, "index": 6, "middle": 6, "ring": 6, "little": 5}  # Table 1 / 25 mm


def _hand():
    """The hand parsed from the committed file, palm welded to the world at P = W."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="sap"), builder
    )
    (model,) = make_parser(plant).AddModels(url=package_url(URDF))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm", model))
    plant.Finalize()
    diagram = builder.Build()
    return diagram, plant, scene_graph, model


# --- parameters ---------------------------------------------------------------------------


def test_params_defaults_and_validation() -> None:
    assert (P.palm_length, P.palm_width, P.palm_thickness) == (0.090, 0.136, 0.020)
    assert P.finger_pitch == pytest.approx(0.034)
    assert P.total_mass == pytest.approx(0.060 + 5 * 0.0168, abs=1e-12)
    assert [(m.digit, m.finger.key) for m in P.mounts()] == list(DIGITS)
    with pytest.raises(ValueError, match=r"palm_width .* too narrow .* need >= 0.134"):
        dataclasses.replace(P, palm_width=0.10)
    with pytest.raises(ValueError, match=r"palm_mass = -1 kg is outside"):
        dataclasses.replace(P, palm_mass=-1)
    with pytest.raises(ValueError, match="thumb_base_z"):
        dataclasses.replace(P, thumb_base_z=0.2)
    with pytest.raises(ValueError, match=r"FFAHandParams.ffa = None .* a FFAParams"):
        FFAHandParams(ffa=None)  # type: ignore[arg-type]


# --- the model file -------------------------------------------------------------------------


def test_committed_urdf_matches_generator() -> None:
    assert URDF.read_text() == ffa_hand_urdf(), (
        "urdf/ffa_hand/ffa_hand.urdf is stale: run `python -m workbench.devices.ffa_hand.model`"
    )


def test_generator_follows_params() -> None:
    wider = dataclasses.replace(P, palm_width=0.150)
    assert 'box size="0.02 0.15 0.09"' in ffa_hand_urdf(wider)
    assert 'box size="0.02 0.136 0.09"' in ffa_hand_urdf()


def test_parses_cleanly_with_five_fingers_and_table_1_segments() -> None:
    assert check_model_file(URDF) == []
    _, plant, _, model = _hand()
    names = joint_names()
    assert len(names) == sum(SEGMENTS.values()) == 27
    expected = tuple(f"{d}_joint_{k}" for d, n in SEGMENTS.items() for k in range(1, n + 1))
    assert names == expected  # finger-major, proximal first
    assert plant.num_positions() == plant.num_velocities() == 27
    for digit, n in SEGMENTS.items():
        chain = [plant.GetJointByName(f"{digit}_joint_{k}", model) for k in range(1, n + 1)]
        assert chain[0].parent_body().name() == "palm"
        for k, joint in enumerate(chain):
            assert joint.child_body().name() == f"{digit}_segment_{k + 1}"
            if k:
                assert joint.parent_body().name() == f"{digit}_segment_{k}"
            assert joint.position_lower_limits()[0] == 0.0
            assert joint.position_upper_limits()[0] == pytest.approx(math.pi / 3)
            assert joint.default_damping() == pytest.approx(P.ffa.damping)
        assert not plant.HasJointNamed(f"{digit}_joint_{n + 1}", model)
    assert link_names() == tuple(n.replace("joint", "segment") for n in names)
    assert finger_tip_frames() == tuple(f"{d}_tip" for d in SEGMENTS)


def test_every_joint_has_a_torque_actuator_without_gains() -> None:
    _, plant, _, model = _hand()
    assert plant.num_actuators() == 27
    for joint, name in zip(joint_names(), actuator_names(), strict=True):
        actuator = plant.GetJointActuatorByName(name, model)
        assert actuator.joint().name() == joint
        assert not actuator.has_controller()  # no PD gains in the file


def test_total_mass_is_palm_plus_five_ffas() -> None:
    _, plant, _, model = _hand()
    context = plant.CreateDefaultContext()
    assert plant.CalcTotalMass(context, [model]) == pytest.approx(0.060 + 5 * 0.0168, rel=1e-12)
    for digit, n in SEGMENTS.items():
        m = sum(plant.GetBodyByName(f"{digit}_segment_{k}").default_mass() for k in range(1, n + 1))
        assert m == pytest.approx(0.0168, rel=1e-12)


def _tip(plant, context, digit: str) -> RigidTransform:
    return plant.GetFrameByName(f"{digit}_tip").CalcPose(context, plant.GetFrameByName("palm"))


def test_frames_follow_the_palm_convention() -> None:
    """Straight fingers II-V leave the distal edge pitched beta from +z toward +x, flexing back
    toward the palm; the opposed thumb stands out of the palm face and flexes toward the
    fingers."""
    _, plant, _, _ = _hand()
    context = plant.CreateDefaultContext()
    s, length = P.finger_pitch, P.palm_length
    beta = P.finger_flexion_offset
    z_f = np.array([math.sin(beta), 0, math.cos(beta)])
    x_f = np.array([math.cos(beta), 0, -math.sin(beta)])
    for digit, y in zip(("index", "middle", "ring", "little"), (1.5, 0.5, -0.5, -1.5), strict=True):
        x_ptip = _tip(plant, context, digit)
        n = SEGMENTS[digit]
        base = np.array([0, y * s, length])
        np.testing.assert_allclose(x_ptip.translation(), base + n * L_SEG * z_f, atol=1e-12)
        np.testing.assert_allclose(x_ptip.rotation().matrix()[:, 2], z_f, atol=1e-12)
        np.testing.assert_allclose(x_ptip.rotation().matrix()[:, 0], x_f, atol=1e-12)
    # opposed thumb: straight out of the palm face (z_F = +x), flexing toward the fingers
    # (x_F = +z) (atol 1e-9: the URDF prints pi/2 to 12 significant digits)
    thumb = _tip(plant, context, "thumb")
    base = np.array([P.palm_thickness / 2, P.thumb_y, P.thumb_base_z])
    np.testing.assert_allclose(
        thumb.translation(), base + 4 * L_SEG * np.array([1, 0, 0]), atol=1e-9
    )
    np.testing.assert_allclose(thumb.rotation().matrix()[:, 2], [1, 0, 0], atol=1e-9)
    np.testing.assert_allclose(thumb.rotation().matrix()[:, 0], [0, 0, 1], atol=1e-9)
    # flexing: every joint at 10 deg moves every finger tip toward +x (the palm normal) and the
    # thumb's toward +z (the fingers)
    straight = {d: _tip(plant, context, d).translation() for d in SEGMENTS}
    plant.SetPositions(context, np.full(27, 10 * math.pi / 180))
    for digit in SEGMENTS:
        moved = _tip(plant, context, digit).translation() - straight[digit]
        assert abs(moved[1]) < 1e-12
        if digit == "thumb":
            assert moved[2] > 0.02, moved
        else:  # along x_F: out along +x, back toward the wrist (-z)
            assert moved @ x_f > 0.02 and moved[2] < 0.0, (digit, moved)


def test_no_self_collision_in_the_rest_pose() -> None:
    diagram, _, scene_graph, _ = _hand()
    context = diagram.CreateDefaultContext()
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    assert query.ComputePointPairPenetration() == []
    pairs = query.ComputeSignedDistancePairwiseClosestPoints(max_distance=0.01)
    inspector = query.inspector()
    distances = {
        tuple(sorted((inspector.GetName(p.id_A), inspector.GetName(p.id_B)))): p.distance
        for p in pairs
    }
    assert distances, "neighbouring fingers should be within 10 mm"
    assert min(distances.values()) > 0.9 * P.finger_gap  # 2 mm between neighbouring FFAs
    # neighbouring fingers' proximal segments are exactly finger_gap apart
    key = ("ffa_hand::index_segment_1_collision", "ffa_hand::middle_segment_1_collision")
    assert distances[tuple(sorted(key))] == pytest.approx(P.finger_gap, abs=1e-9)


def test_scene_rests_straight_palm_up() -> None:
    """Zero actuation, palm up: gravity presses the limp fingers onto q = 0; 1 s stays there."""
    diagram, plant, _ = build_scene(SCENE)
    simulator = Simulator(diagram)
    simulator.AdvanceTo(1.0)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    x = plant.GetPositionsAndVelocities(context)
    assert np.all(np.isfinite(x))
    q = plant.GetPositions(context)
    assert np.all(np.abs(q) < 1e-5), q
    palm = plant.GetBodyByName("palm").EvalPoseInWorld(context)
    np.testing.assert_allclose(palm.rotation().matrix()[:, 0], [0, 0, 1], atol=1e-12)  # x_P up
