"""BCL-13 (002 §II-A): parameters, the pneumatic statics helpers, the model file against its
generator, its joints, limits, actuators and mass, the no-load equilibrium under pressure through
Drake, gravity sag, the thumb's opposition workspace and the scene."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem

from workbench.core.models import build_scene, check_scene, make_parser, package_url
from workbench.core.paths import model_dir
from workbench.devices.bcl13.model import (
    actuator_names,
    bcl13_urdf,
    joint_names,
    link_names,
    tip_frame_names,
)
from workbench.devices.bcl13.params.hand import (
    BCL13Params,
    equilibrium_angle,
    joint_labels,
    pressure_for_angle,
)

P = BCL13Params()
DEG = math.pi / 180
URDF = model_dir() / "bcl13" / "bcl13.urdf"
SCENE = model_dir() / "bcl13" / "scene.dmd.yaml"
UPPER = np.array(P.upper)
K = np.array(P.stiffness)
KAPPA = np.array(P.torque_per_pressure)
REST = np.array(P.rest_angle)


# --- parameters and statics helpers --------------------------------------------------------


def test_labels_and_default_numbers() -> None:
    assert joint_labels() == tuple(f"B-{i}" for i in range(1, 14))
    # 200 g palm + thumb 16 + 12 + 8 + 3 fingers x (15 + 10 + 6) + 10 g thumb base
    assert P.total_mass == pytest.approx(0.339, abs=1e-12)
    assert P.max_pressure == 150e3 and P.operating_pressure == 110e3
    # the no-load reach at the operating pressure is the upper limit: kappa = k (upper - rest)
    # / p_op
    np.testing.assert_allclose(KAPPA * P.operating_pressure / K + REST, UPPER, rtol=1e-12)
    with pytest.raises(ValueError, match="operating_pressure"):
        dataclasses.replace(P, operating_pressure=160e3)
    # distal joints are softer and weaker than proximal ones, on every digit
    for idx in ((0, 1, 2), (3, 4, 5), (6, 7, 8), (9, 10, 11)):
        assert K[idx[0]] > K[idx[1]] > K[idx[2]]
        assert P.effort_limit[idx[0]] > P.effort_limit[idx[1]] > P.effort_limit[idx[2]]


def test_fist_torque_holds_the_700_g_bottle() -> None:
    """The docstring's estimate: 12 contacts of 1.72 N need (0.20, 0.09, 0.018) N m on a finger
    and (0.19, 0.105, 0.026) N m on the thumb; at the operating pressure (the least the fist
    commands) blocked by the 65 mm bottle at (45, 50, 33) deg (fingers) / half the range
    (thumb) the joints still give k (upper - theta)."""
    weight = 0.7 * 9.81
    per_contact = 1.5 * weight / 0.5 / 12  # safety 1.5, mu = 0.5, 4 digits x 3 phalanges
    assert per_contact == pytest.approx(1.717, abs=1e-3)
    arms = {  # [m] summed moment arms of the distal contacts about each joint (docstring)
        "thumb": (0.112, 0.061, 0.015),
        "index": (0.116, 0.047, 0.0095),
        "middle": (0.119, 0.053, 0.0105),
        "ring": (0.115, 0.052, 0.010),
    }
    blocked = {"thumb": UPPER[0:3] / 2, **dict.fromkeys(("index", "middle", "ring"), None)}
    for digit, idx in (("thumb", 0), ("index", 3), ("middle", 6), ("ring", 9)):
        theta_b = blocked[digit]
        if theta_b is None:
            theta_b = np.array([45.0, 50.0, 33.0]) * DEG
        available = KAPPA[idx : idx + 3] * P.operating_pressure - K[idx : idx + 3] * theta_b
        required = per_contact * np.array(arms[digit])
        assert np.all(available >= required), (digit, available, required)


def test_equilibrium_and_pressure_are_inverse() -> None:
    p = np.linspace(0.0, P.operating_pressure, 7)[:, None] * np.ones(13)
    theta = equilibrium_angle(P, p)
    assert theta.shape == (7, 13)
    np.testing.assert_allclose(theta[0], REST)
    np.testing.assert_allclose(theta[-1], UPPER, rtol=1e-12)  # operating pressure: upper limit
    np.testing.assert_allclose(theta[3], REST + KAPPA * 55e3 / K)  # hand calculation
    np.testing.assert_allclose(pressure_for_angle(P, theta), p, rtol=1e-12, atol=1e-9)


def test_pressure_saturates_and_nan_passes_through() -> None:
    theta = np.array(UPPER) * 1.5
    theta[0] = -0.2  # below rest: no negative gauge pressure
    theta[5] = np.nan
    p = pressure_for_angle(P, theta)
    assert p[0] == 0.0
    assert np.isnan(p[5]) and np.sum(np.isnan(p)) == 1
    assert np.all(p[np.isfinite(p)][1:] == P.max_pressure)  # saturation filter (002 §II-C)
    over = equilibrium_angle(P, np.full(13, 2 * P.max_pressure))
    # pressure clipped at the bearable max_pressure, not extrapolated
    np.testing.assert_allclose(over, REST + KAPPA * P.max_pressure / K, rtol=1e-12)


@pytest.mark.parametrize("bad", [np.zeros(12), np.zeros((3, 14)), 0.0])
def test_helpers_reject_wrong_shapes(bad) -> None:
    with pytest.raises(ValueError, match=r"expected \(\.\.\., 13\)"):
        pressure_for_angle(P, bad)
    with pytest.raises(ValueError, match=r"expected \(\.\.\., 13\)"):
        equilibrium_angle(P, bad)


def test_params_validation_names_field_joint_and_range() -> None:
    # entry 4 of a B-order tuple is joint B-5
    with pytest.raises(ValueError, match=r"BCL13Params.stiffness\[4\] = -1.0 N m/rad is outside"):
        dataclasses.replace(P, stiffness=(*P.stiffness[:4], -1.0, *P.stiffness[5:]))
    with pytest.raises(ValueError, match=r"link_length = .* has 12 values; expected 13 values"):
        dataclasses.replace(P, link_length=P.link_length[:12])
    with pytest.raises(ValueError, match=r"link_length = \[.*\] must be a tuple of 13 .* list"):
        dataclasses.replace(P, link_length=list(P.link_length))
    b2 = {name: (getattr(P, name)[0], 0.5, *getattr(P, name)[2:]) for name in ("lower", "upper")}
    with pytest.raises(ValueError, match=r"joint B-2 lower = 0.5 rad must be below upper = 0.5"):
        dataclasses.replace(P, **b2, rest_angle=(0.0, 0.5, *P.rest_angle[2:]))
    with pytest.raises(ValueError, match=r"B-1 rest_angle = 1.5 rad must lie in its range"):
        dataclasses.replace(P, rest_angle=(1.5, *P.rest_angle[1:]))
    with pytest.raises(ValueError, match=r"max_pressure = -1.*Pa"):
        dataclasses.replace(P, max_pressure=-1.0)


# --- the model file --------------------------------------------------------------------------


def test_committed_urdf_is_up_to_date() -> None:
    assert URDF.read_text() == bcl13_urdf(), (
        "urdf/bcl13/bcl13.urdf is stale: run `python -m workbench.devices.bcl13.model`."
    )


def _plant(X_WP: RigidTransform, gravity: bool = True, contact: bool = True):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="sap"), builder
    )
    make_parser(plant).AddModels(url=package_url(URDF))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm"), X_WP)
    if not gravity:
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    if not contact:  # "no load": the fist's thumb would otherwise rest on the fingers
        ids = [
            g
            for b in (*link_names(), "palm")
            for g in plant.GetCollisionGeometriesForBody(plant.GetBodyByName(b))
        ]
        scene_graph.collision_filter_manager().Apply(
            CollisionFilterDeclaration().ExcludeWithin(GeometrySet(ids))
        )
    return builder, plant, scene_graph


@pytest.fixture(scope="module")
def hand():
    builder, plant, scene_graph = _plant(RigidTransform())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    return plant, plant.GetMyMutableContextFromRoot(context), scene_graph, diagram, context


def test_joints_limits_actuators_and_mass(hand) -> None:
    plant, context, *_ = hand
    assert plant.num_positions() == 13 and plant.num_actuators() == 13
    actuated = [plant.get_joint_actuator(a).joint().name() for a in plant.GetJointActuatorIndices()]
    assert actuated == list(joint_names())  # B order
    assert joint_names()[0] == "B1_thumb_cmc" and joint_names()[12] == "B13_thumb_opposition"
    for i, (jname, aname) in enumerate(zip(joint_names(), actuator_names(), strict=True)):
        joint = plant.GetJointByName(jname)
        assert joint.child_body().name() == link_names()[i]
        # the URDF prints 12 significant digits
        assert joint.position_lower_limits()[0] == pytest.approx(P.lower[i], abs=1e-11)
        assert joint.position_upper_limits()[0] == pytest.approx(P.upper[i], abs=1e-11)
        assert joint.default_damping() == pytest.approx(P.damping[i], rel=1e-12)
        actuator = plant.GetJointActuatorByName(aname)
        assert not actuator.has_controller()
        assert actuator.effort_limit() == pytest.approx(KAPPA[i] * P.max_pressure, rel=1e-12)
        assert actuator.joint().name() == jname
    assert plant.CalcTotalMass(context) == pytest.approx(P.total_mass, abs=1e-12)


def test_frames_follow_the_palm_convention(hand) -> None:
    """P: +z wrist -> finger bases, +x palm normal (flexion side), +y toward the thumb."""
    plant, context, *_ = hand
    plant.SetPositions(context, np.zeros(13))
    W = plant.world_frame()

    def tip(name: str) -> np.ndarray:
        return plant.CalcPointsPositions(context, plant.GetFrameByName(name), np.zeros(3), W)[:, 0]

    thumb, index, middle, ring = (tip(n) for n in tip_frame_names())
    length = P.palm_length + sum(P.link_length[6:9])
    np.testing.assert_allclose(middle, [0, 0, length], atol=1e-12)  # straight along +z
    assert index[1] == pytest.approx(P.finger_spacing) and ring[1] == -P.finger_spacing
    assert thumb[1] > index[1]  # thumb on +y
    plant.GetJointByName("B8_middle_pip").set_angle(context, math.pi / 2)
    tip_flexed = tip("middle_tip")
    # middle and distal links now point along +x
    assert tip_flexed[0] == pytest.approx(P.link_length[7] + P.link_length[8], abs=1e-12)
    assert tip_flexed[2] == pytest.approx(P.palm_length + P.link_length[6], abs=1e-12)
    plant.SetPositions(context, np.zeros(13))
    # full opposition (120 deg about -(1, -1, 1)/sqrt(3)): the straight thumb points out of
    # the palm (+x) from its base beside the palm's thumb-side edge
    plant.GetJointByName("B13_thumb_opposition").set_angle(context, 2 * math.pi / 3)
    thumb_opposed = tip("thumb_tip")
    base_y = P.palm_width / 2 + max(P.link_radius[0:3]) + 1e-3
    reach = P.link_length[12] + sum(P.link_length[0:3])
    np.testing.assert_allclose(thumb_opposed, [reach, base_y, P.thumb_base_z], atol=1e-9)
    # ... and flexes toward the fingertips (+z of P) and across, toward the index (-y)
    plant.GetJointByName("B1_thumb_cmc").set_angle(context, 0.5)
    flexed = tip("thumb_tip")
    assert flexed[2] > P.thumb_base_z + 0.02 and flexed[1] < base_y - 0.01


def test_thumb_opposition_forms_a_common_workspace(hand) -> None:
    """At the opposition limit the flexed thumb's tip meets the index and middle tips (well
    within touching: centre distance below half the sum of the distal capsules' radii, on a
    coarse grid); without opposition it stays several times further away (002 §II-A)."""
    plant, context, *_ = hand
    W = plant.world_frame()
    names = joint_names()

    def tips(tip: str, idx, q13: float = 0.0) -> np.ndarray:
        grids = [np.linspace(0.0, P.upper[i], 6) for i in idx]
        out = []
        for values in itertools.product(*grids):
            plant.SetPositions(context, np.zeros(13))
            plant.GetJointByName(names[12]).set_angle(context, q13)
            for i, v in zip(idx, values, strict=True):
                plant.GetJointByName(names[i]).set_angle(context, v)
            frame = plant.GetFrameByName(tip)
            out.append(plant.CalcPointsPositions(context, frame, np.zeros(3), W)[:, 0])
        return np.array(out)

    def closest(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.min(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)))

    index, middle = tips("index_tip", (3, 4, 5)), tips("middle_tip", (6, 7, 8))
    opposed = tips("thumb_tip", (0, 1, 2), P.upper[12])
    lateral = tips("thumb_tip", (0, 1, 2), 0.0)
    touch_index = P.link_radius[2] + P.link_radius[5]  # thumb and index distal capsules
    touch_middle = P.link_radius[2] + P.link_radius[8]
    assert closest(opposed, index) < 0.5 * touch_index  # well within touching
    assert closest(opposed, middle) < 0.5 * touch_middle
    # Without opposition the thumb flexes across the palm (oblique axis): it comes near the
    # flexed fingertips close to the palm, but much less close than opposed (measured 12.3 and
    # 6.7 mm vs 0.5 and 2.2 mm).
    assert closest(lateral, index) > max(5e-3, 3 * closest(opposed, index))
    assert closest(lateral, middle) > max(5e-3, 2 * closest(opposed, middle))


def test_no_contact_in_the_straight_hand(hand) -> None:
    plant, context, scene_graph, _diagram, root = hand
    plant.SetPositions(context, np.zeros(13))
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(root))
    assert query.ComputePointPairPenetration() == []
    inspector = query.inspector()
    assert len(inspector.GetAllGeometryIds()) >= 2 * 14  # visual + collision per body
    for body in (*link_names(), "palm"):
        (gid,) = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(body))
        props = inspector.GetProximityProperties(gid)
        assert props.GetProperty("material", "coulomb_friction").static_friction() == 0.8


# --- pressure statics through Drake ------------------------------------------------------------


class _SoftJoints(LeafSystem):
    """tau = kappa p - k (q - rest): the pneumatic torque at constant pressure plus the elastic
    return, from the plant state (the damping is the URDF's joint damping)."""

    def __init__(self, plant, pressure: np.ndarray) -> None:
        super().__init__()
        self._p = np.asarray(pressure, dtype=float)
        self._rows = _b_rows(plant)
        self._state = self.DeclareVectorInputPort(name="state", size=26)
        self.DeclareVectorOutputPort(name="torque", size=13, calc=self._calc)

    def _calc(self, context, output: BasicVector) -> None:
        q = self._state.Eval(context)[self._rows]  # B order
        output.SetFromVector(KAPPA * self._p - K * (q - REST))  # actuators are in B order


def _b_rows(plant) -> list[int]:
    """Rows of the plant's q (and v) holding B-1 .. B-13 (Drake orders them by the tree)."""
    return [plant.GetJointByName(n).position_start() for n in joint_names()]


def _settle(
    pressure: np.ndarray,
    X_WP: RigidTransform,
    gravity: bool,
    seconds: float = 1.0,
    contact: bool = True,
):
    builder, plant, _ = _plant(X_WP, gravity, contact)
    soft = builder.AddSystem(_SoftJoints(plant, pressure))
    builder.Connect(plant.get_state_output_port(), soft.get_input_port())
    builder.Connect(soft.get_output_port(), plant.get_actuation_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(seconds)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    rows = _b_rows(plant)
    return plant, context, plant.GetPositions(context)[rows], plant.GetVelocities(context)[rows]


#: palm horizontal facing down (x_P = -z_W): gravity flexes every finger, the worst case
X_PALM_DOWN = RigidTransform(RollPitchYaw(0.0, math.pi / 2, 0.0), [0.0, 0.0, 0.3])


def test_operating_pressure_reaches_the_upper_limits_without_load() -> None:
    _, _, q, v = _settle(
        np.full(13, P.operating_pressure), RigidTransform(), gravity=False, contact=False
    )
    np.testing.assert_allclose(q, UPPER, atol=2e-3)  # at the limit: rest + kappa p_op / k
    assert np.max(np.abs(v)) < 1e-3


def test_max_pressure_fist_closes_on_itself() -> None:
    """With contact, the full fist's thumb presses on the flexed fingers: the fingers it touches
    stop short of their limits (a load) and the state stays finite and within the limits. (The
    thumb still creeps over the fingers at ~0.05 rad/s after 1 s: point contact, README.)"""
    _, _, q, v = _settle(np.full(13, P.max_pressure), RigidTransform(), gravity=True)
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(v))
    assert np.all(q <= UPPER + 2e-3) and np.all(q >= -2e-3)
    assert np.min(q - UPPER) < -0.1  # something blocks: the thumb meets the index


def test_half_pressure_equilibrium_matches_the_static_relation() -> None:
    p = np.full(13, 0.5 * P.operating_pressure)
    _, _, q, _ = _settle(p, RigidTransform(), gravity=False, contact=False)
    np.testing.assert_allclose(q, equilibrium_angle(P, p), atol=1e-4)
    np.testing.assert_allclose(q, UPPER / 2, atol=1e-4)


def test_gravity_sag_is_small_and_as_predicted() -> None:
    """Palm down, half pressure: Drake's equilibrium solves k (q - rest) = kappa p + tau_g(q);
    the sag tau_g / k stays below 2 deg on every joint (the largest on B-13)."""
    p = np.full(13, 0.5 * P.operating_pressure)
    plant, context, q, _ = _settle(p, X_PALM_DOWN, gravity=True, seconds=1.5, contact=False)
    tau_g = plant.CalcGravityGeneralizedForces(context)[_b_rows(plant)]
    np.testing.assert_allclose(K * (q - REST), KAPPA * p + tau_g, atol=2e-5)
    sag = q - equilibrium_angle(P, p)
    assert np.max(np.abs(sag)) < 2.0 * DEG
    assert np.max(np.abs(sag[3:6])) > 0.5 * DEG  # gravity does flex the index (not vacuous)


def test_scene_steps_and_the_hanging_hand_stays_straight() -> None:
    assert check_scene(SCENE, duration=1.0) == []
    diagram, plant, _ = build_scene(SCENE)
    simulator = Simulator(diagram)
    simulator.AdvanceTo(1.0)
    q = plant.GetPositions(plant.GetMyContextFromRoot(simulator.get_context()))
    assert np.all(np.isfinite(q))
    np.testing.assert_allclose(q, 0.0, atol=1e-6)  # hanging fingers: no gravity torque at q = 0
