"""000 piezoresistive taxel arrays: layout, divider law, footprint assignment through Drake."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    Box,
    HydroelasticContactRepresentation,
    ProximityProperties,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ContactModel,
    CoulombFriction,
    MultibodyPlant,
)
from pydrake.multibody.tree import BodyIndex, SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from workbench.devices.ffa_hand.params.taxels import (
    TaxelArrayParams,
    adc_counts_from_voltage,
    load_from_voltage,
    pressure_from_voltage,
    voltage_from_load,
    voltage_from_pressure,
)
from workbench.devices.ffa_hand.systems.taxel_array import TaxelArray, assign_to_taxels

P = TaxelArrayParams()
CENTRES = np.array([-16.5e-3, -5.5e-3, 5.5e-3, 16.5e-3])  # [m] (i - 1.5) * (7 + 4) mm
PAD = (20e-3, 60e-3, 5e-3)  # [m] box pad body, long side along B's y
R_SPHERE = 2e-3  # [m]
DEPTH = 0.1e-3  # [m] penetration of the sphere into the pad
# Pad frame S on the top face, z_S = z_B (outward), x_S along B's y (the finger's long axis).
X_BS = RigidTransform(RotationMatrix.MakeZRotation(math.pi / 2), [0.0, 0.0, PAD[2] / 2])
X_WB = [
    RigidTransform(RollPitchYaw(0.3, -0.2, 0.7), [0.1, -0.05, 0.2]),
    RigidTransform(RollPitchYaw(-0.4, 0.1, 2.0), [-0.2, 0.1, 0.3]),
]


# --- params and the divider law
def test_layout_from_000() -> None:
    assert (P.num_taxels, P.side, P.gap) == (4, 7e-3, 4e-3)
    assert P.pitch == pytest.approx(11e-3)
    assert P.area == pytest.approx(49e-6)
    np.testing.assert_allclose(P.centres, CENTRES, atol=1e-15)
    assert P.sample_period == pytest.approx(0.01)  # 000: 100 Hz


def test_params_validation_names_field() -> None:
    with pytest.raises(ValueError, match=r"TaxelArrayParams\.side = -0\.001 m"):
        TaxelArrayParams(side=-1e-3)
    with pytest.raises(ValueError, match="num_taxels"):
        TaxelArrayParams(num_taxels=0)
    with pytest.raises(ValueError, match="supply_voltage"):
        TaxelArrayParams(supply_voltage=6.0)


def test_voltage_law_idle_worked_values_monotone_saturating() -> None:
    assert P.idle_voltage == pytest.approx(2.5)
    assert voltage_from_load(0.0) == pytest.approx(2.5)
    # P = P0 (0.49 N): R = R0/2 -> V = 5 * 10 / 30 = 5/3; P = 10 P0 (4.9 N): R = R0/11 -> 5/12
    assert voltage_from_load(0.49) == pytest.approx(5.0 / 3.0, rel=1e-12)
    assert voltage_from_pressure(100e3) == pytest.approx(5.0 / 12.0, rel=1e-12)
    f = np.linspace(0.0, 50.0, 2001)
    v = voltage_from_load(f)
    dv = np.diff(v)
    assert np.all(dv < 0.0)  # the "voltage drop" grows with the load
    assert np.all(np.diff(dv) > 0.0)  # convex: the drop saturates
    assert 0.0 < v[-1] < 0.05  # -> 0 V, never below
    assert abs(dv[-1]) < 1e-3 * abs(dv[0])


def test_voltage_law_round_trip_and_bad_inputs() -> None:
    f = np.linspace(0.0, 20.0, 201)
    np.testing.assert_allclose(load_from_voltage(voltage_from_load(f)), f, rtol=1e-9, atol=1e-12)
    p = dataclasses.replace(P, exponent=1.7, reference_resistance=5e3)
    x = np.linspace(0.0, 3e5, 101)
    np.testing.assert_allclose(
        pressure_from_voltage(voltage_from_pressure(x, p), p), x, rtol=1e-9, atol=1e-6
    )
    assert pressure_from_voltage(2.6) == 0.0  # above idle (noise): no load
    with pytest.raises(ValueError, match="compression only"):
        voltage_from_load(-0.1)
    with pytest.raises(ValueError, match="cannot be inverted"):
        pressure_from_voltage(0.0)
    assert adc_counts_from_voltage(2.5) == 512.0
    assert adc_counts_from_voltage(7.0) == 1023.0


# --- footprint assignment (plain function)
def test_assign_to_taxels_footprints_gaps_and_surface() -> None:
    half = 3.5e-3
    pts = np.array(
        [
            [CENTRES[0], 0.0, 0.0],  # taxel 0
            [CENTRES[2] + half, -half, 0.0],  # taxel 2, corner (closed square)
            [CENTRES[3] - 1e-3, 2e-3, -1e-4],  # taxel 3
            [-11e-3, 0.0, 0.0],  # gap between 0 and 1
            [0.0, 0.0, 0.0],  # gap between 1 and 2
            [CENTRES[1], half + 1e-4, 0.0],  # beside taxel 1
            [25e-3, 0.0, 0.0],  # beyond the array
            [CENTRES[1], 0.0, -5e-3],  # off the surface (back face)
        ]
    )
    f = np.array([1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0])
    np.testing.assert_allclose(assign_to_taxels(pts, f, P), [1.0, 0.0, 2.0, 4.0])
    # without z every point counts by (x, y) only
    np.testing.assert_allclose(assign_to_taxels(pts[:, :2], f, P), [1.0, 128.0, 2.0, 4.0])
    np.testing.assert_array_equal(assign_to_taxels(np.zeros((0, 3)), [], P), np.zeros(4))
    with pytest.raises(ValueError, match=r"expected \(K, 2\) or \(K, 3\)"):
        assign_to_taxels(np.zeros((2, 4)), [1.0, 1.0], P)
    with pytest.raises(ValueError, match=">= 0"):
        assign_to_taxels(np.zeros((1, 3)), [-1.0], P)


# --- through Drake
def _build(num_pads: int = 1, hydro: bool = False, gravity: bool = True, polygon=False, **kw):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    assert isinstance(plant, MultibodyPlant) and isinstance(scene_graph, SceneGraph)
    plant.set_contact_model(
        ContactModel.kHydroelasticWithFallback if hydro else ContactModel.kPoint
    )
    if polygon:
        plant.set_contact_surface_representation(HydroelasticContactRepresentation.kPolygon)

    def props(modulus: float, res: float) -> ProximityProperties:
        pp = ProximityProperties()
        AddContactMaterial(
            dissipation=0.0, point_stiffness=1e4, friction=CoulombFriction(0.5, 0.5), properties=pp
        )
        if hydro:
            AddCompliantHydroelasticProperties(
                resolution_hint=res, hydroelastic_modulus=modulus, properties=pp
            )
        return pp

    inertia = SpatialInertia(0.01, np.zeros(3), UnitInertia.SolidSphere(1e-2))
    pads = []
    for k in range(num_pads):
        body = plant.AddRigidBody(f"pad{k}", inertia)
        plant.RegisterCollisionGeometry(
            body, RigidTransform(), Box(*PAD), f"pad{k}", props(1e6, 2e-3)
        )
        plant.WeldFrames(plant.world_frame(), body.body_frame(), X_WB[k])
        pads.append(body)
    ball = plant.AddRigidBody("ball", inertia)
    plant.RegisterCollisionGeometry(
        ball, RigidTransform(), Sphere(R_SPHERE), "ball", props(1e6, 0.5e-3)
    )
    if not gravity:
        plant.mutable_gravity_field().set_gravity_vector(np.zeros(3))
    plant.Finalize()
    taxels = builder.AddSystem(
        TaxelArray(plant, [b.index() for b in pads], [X_BS] * num_pads, **kw)
    )
    builder.Connect(
        plant.get_contact_results_output_port(), taxels.get_contact_results_input_port()
    )
    builder.Connect(plant.get_body_poses_output_port(), taxels.get_body_poses_input_port())
    diagram = builder.Build()
    return diagram, plant, ball, taxels


def _press(diagram, plant, ball, pad: int, x_S: float, y_S: float, depth: float = DEPTH):
    """Context with the ball pressed ``depth`` into pad ``pad`` at (x_S, y_S) of its frame S."""
    ctx = diagram.CreateDefaultContext()
    X_WS = X_WB[pad] @ X_BS
    plant.SetFreeBodyPose(
        plant.GetMyMutableContextFromRoot(ctx),
        ball,
        RigidTransform(X_WS @ np.array([x_S, y_S, R_SPHERE - depth])),
    )
    return ctx


def _total_normal(plant, ctx, pad: int) -> float:
    """|sum of contact forces . z_S| straight from the plant's contact results."""
    results = plant.get_contact_results_output_port().Eval(plant.GetMyContextFromRoot(ctx))
    z_W = (X_WB[pad] @ X_BS).rotation().matrix()[:, 2]
    total = np.zeros(3)
    for i in range(results.num_point_pair_contacts()):
        total += results.point_pair_contact_info(i).contact_force()
    for i in range(results.num_hydroelastic_contacts()):
        total += results.hydroelastic_contact_info(i).F_Ac_W().translational()
    return abs(float(total @ z_W))


@pytest.mark.parametrize("i", range(4))
@pytest.mark.parametrize("offset", [(0.0, 0.0), (2.5e-3, -3.0e-3), (-3.2e-3, 3.2e-3)])
def test_point_contact_load_lands_in_its_taxel(i: int, offset: tuple[float, float]) -> None:
    diagram, plant, ball, taxels = _build()
    ctx = _press(diagram, plant, ball, 0, CENTRES[i] + offset[0], offset[1])
    load = taxels.get_taxel_load_output_port().Eval(taxels.GetMyContextFromRoot(ctx))
    total = _total_normal(plant, ctx, 0)
    assert total > 0.1  # ~ k d = 1e4 N/m * 0.1 mm = 1 N (point stiffness combined)
    expected = np.zeros(4)
    expected[i] = total
    np.testing.assert_allclose(load, expected, rtol=1e-12, atol=1e-12)
    ((p_S, _),) = taxels.contacts_in_pad_frame(taxels.GetMyContextFromRoot(ctx))
    np.testing.assert_allclose(p_S[0, :2], [CENTRES[i] + offset[0], offset[1]], atol=1e-9)
    assert abs(p_S[0, 2]) <= DEPTH


@pytest.mark.parametrize("x_S", [-11e-3, 0.0, 11e-3, 22e-3])
def test_point_contact_in_a_gap_or_outside_loads_no_taxel(x_S: float) -> None:
    diagram, plant, ball, taxels = _build()
    ctx = _press(diagram, plant, ball, 0, x_S, 0.0)
    assert _total_normal(plant, ctx, 0) > 0.1
    load = taxels.get_taxel_load_output_port().Eval(taxels.GetMyContextFromRoot(ctx))
    np.testing.assert_array_equal(load, np.zeros(4))


def test_second_finger_block_and_voltage_drop() -> None:
    diagram, plant, ball, taxels = _build(num_pads=2, params=dataclasses.replace(P, noise_std=0))
    ctx = _press(diagram, plant, ball, 1, CENTRES[1], 1e-3)
    sub = taxels.GetMyContextFromRoot(ctx)
    load = taxels.get_taxel_load_output_port().Eval(sub)
    total = _total_normal(plant, ctx, 1)
    np.testing.assert_allclose(load, [0, 0, 0, 0, 0, total, 0, 0], rtol=1e-12, atol=1e-12)
    # before the first sample: quantised idle voltage everywhere
    np.testing.assert_allclose(taxels.get_taxel_voltage_output_port().Eval(sub), 2.5)
    sub.SetDiscreteState(taxels.EvalUniquePeriodicDiscreteUpdate(sub))
    v = taxels.get_taxel_voltage_output_port().Eval(sub)
    expected = np.full(8, 2.5)
    expected[5] = P.lsb * math.floor(voltage_from_load(total) / P.lsb)
    np.testing.assert_allclose(v, expected, rtol=0, atol=1e-12)
    assert v[5] < 2.5 - 0.1
    assert taxels.sample_count(sub) == 1


@pytest.mark.parametrize("polygon", [False, True])  # triangle / polygon contact surfaces
def test_hydroelastic_patch_integrates_into_its_taxel(polygon: bool) -> None:
    diagram, plant, ball, taxels = _build(hydro=True, polygon=polygon)
    ctx = _press(diagram, plant, ball, 0, CENTRES[2], 0.0, depth=0.2e-3)
    results = plant.get_contact_results_output_port().Eval(plant.GetMyContextFromRoot(ctx))
    assert results.num_hydroelastic_contacts() == 1
    assert results.num_point_pair_contacts() == 0
    load = taxels.get_taxel_load_output_port().Eval(taxels.GetMyContextFromRoot(ctx))
    total = _total_normal(plant, ctx, 0)
    assert total > 0.0
    np.testing.assert_allclose(load, [0.0, 0.0, total, 0.0], rtol=1e-9, atol=1e-12)
    # a patch straddling the 1-2 gap: the faces over the gap load nothing, the halves split
    ctx = _press(diagram, plant, ball, 0, 0.0, 0.0, depth=0.2e-3)
    load = taxels.get_taxel_load_output_port().Eval(taxels.GetMyContextFromRoot(ctx))
    np.testing.assert_array_equal(load, np.zeros(4))  # patch radius ~1.1 mm < 2 mm half gap
    # centred on the inner edge of taxel 2 (x = 2 mm): about half the patch is on the taxel
    ctx = _press(diagram, plant, ball, 0, 2e-3, 0.0, depth=0.2e-3)
    load = taxels.get_taxel_load_output_port().Eval(taxels.GetMyContextFromRoot(ctx))
    total = _total_normal(plant, ctx, 0)
    assert load[[0, 1, 3]].tolist() == [0.0, 0.0, 0.0]
    assert 0.25 * total < load[2] < 0.75 * total


def test_sampled_at_100_hz_with_seeded_noise() -> None:
    diagram, plant, ball, taxels = _build(gravity=False, seed=7)
    attr = taxels.GetUniquePeriodicDiscreteUpdateAttribute()
    assert attr.period_sec() == pytest.approx(0.01) and attr.offset_sec() == 0.0
    ctx = diagram.CreateDefaultContext()
    plant.SetFreeBodyPose(
        plant.GetMyMutableContextFromRoot(ctx), ball, RigidTransform([0.0, 0.0, 2.0])
    )
    sim = Simulator(diagram, ctx)
    sim.AdvanceTo(0.1 + 1e-9)
    sub = taxels.GetMyContextFromRoot(ctx)
    assert taxels.sample_count(sub) == 11  # t = 0, 0.01, ..., 0.1
    v = taxels.get_taxel_voltage_output_port().Eval(sub)
    np.testing.assert_allclose(v, P.lsb * np.floor((2.5 + P.noise_std * taxels.noise(10)) / P.lsb))
    np.testing.assert_allclose(v / P.lsb, np.round(v / P.lsb), atol=1e-9)  # quantised
    # sample k is a pure function of (seed, k): order and instance do not matter
    _, _, _, same = _build(seed=7)
    _, _, _, other = _build(seed=8)
    loads = np.array([0.0, 0.3, 1.0, 5.0])
    seq = [taxels.reading(loads, k) for k in (0, 1, 2000, 3)]
    again = [same.reading(loads, k) for k in (3, 2000, 1, 0)][::-1]
    for a, b in zip(seq, again, strict=True):
        np.testing.assert_array_equal(a, b)
    assert any(
        not np.array_equal(taxels.reading(loads, k), other.reading(loads, k)) for k in range(5)
    )
    quiet = taxels.quantise(voltage_from_load(loads))
    spread = np.std([taxels.reading(loads, k) - quiet for k in range(2000)], axis=0)
    np.testing.assert_allclose(spread, P.noise_std, rtol=0.15)


def test_constructor_rejects_bad_arguments() -> None:
    _, plant, _, taxels = _build()
    pad = taxels._bodies[0]
    with pytest.raises(ValueError, match="RigidTransforms"):
        TaxelArray(plant, [BodyIndex(pad)], [])
    with pytest.raises(ValueError, match="BodyIndex"):
        TaxelArray(plant, [pad], [X_BS])
    with pytest.raises(ValueError, match="seed"):
        TaxelArray(plant, [BodyIndex(pad)], [X_BS], seed=-1)
