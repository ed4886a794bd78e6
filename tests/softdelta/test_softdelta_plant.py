"""SoftDelta / Rigid Delta plant (001 §III-B, §IV-A.2): constraints, statics, PD, inputs."""

from __future__ import annotations

import functools
import math
import time

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from scipy.optimize import brentq

from workbench.core.paths import model_dir
from workbench.devices.softdelta import kinematics as kin
from workbench.devices.softdelta.diagram import (
    SoftDeltaConfig,
    SoftDeltaDiagram,
    build_softdelta_diagram,
    initial_state,
)
from workbench.devices.softdelta.model import softdelta_urdf
from workbench.devices.softdelta.params.delta import GRASP_Q, SoftDeltaGeometry
from workbench.devices.softdelta.params.qbmove import (
    spring_stiffness,
    spring_torque,
    unloaded_angle,
)

CONSTRAINT_TOL = 1e-4  # [m] platform vs forward(q), and forearm length error
STIFF_PRESET = 0.9  # [rad] near the 0.957 rad saturation (83.5 N m/rad, 001 Fig. 4d)


def _simulate(
    d: SoftDeltaDiagram, q0: float, command: np.ndarray, duration: float, force=(0.0, 0.0, 0.0)
) -> tuple[Simulator, float, float]:
    """Run from the consistent pose ``q0``; returns (simulator, wall time [s], max violation)."""
    ctx = d.diagram.CreateDefaultContext()
    d.set_initial_state(ctx, q0)
    name = "desired_state" if d.config.robot == "rigid" else "equilibrium_preset"
    d.diagram.GetInputPort(f"softdelta.{name}").FixValue(ctx, command)
    d.diagram.GetInputPort("softdelta.platform_force").FixValue(ctx, np.asarray(force, dtype=float))
    sim = Simulator(d.diagram, ctx)
    sim.Initialize()
    worst, wall = 0.0, 0.0
    for t in np.linspace(0.1, duration, round(duration / 0.1)):
        t0 = time.perf_counter()
        sim.AdvanceTo(float(t))
        wall += time.perf_counter() - t0
        worst = max(worst, d.constraint_violation(ctx))
    return sim, wall, worst


def _q(d: SoftDeltaDiagram, sim: Simulator) -> np.ndarray:
    return d.port("softdelta.joint_state").Eval(sim.get_context())


@functools.cache
def _settled(robot: str) -> tuple[SoftDeltaDiagram, Simulator, float, float]:
    """3 s from the grasp pose, commanded to hold it (the RTF is measured, not asserted)."""
    d = build_softdelta_diagram(SoftDeltaConfig(robot=robot))
    sim, wall, worst = _simulate(d, GRASP_Q, d.command(GRASP_Q), 3.0)
    print(f"\n{robot}: 3 s simulated in {wall:.2f} s, real-time factor {3.0 / wall:.2f}")
    return d, sim, wall, worst


def _equilibrium(d: SoftDeltaDiagram, q_eq: float, preset: float) -> float:
    """[rad] q solving spring torque(q) = hold torque(q) (symmetric pose, 001 §III-B eq. 1)."""
    p = d.config.qbmove

    def residual(q: float) -> float:
        return float(spring_torque(q, q_eq + preset, q_eq - preset, p)) - d.hold_torque(q)[0]

    return brentq(residual, q_eq - 1.0, q_eq + 0.1, xtol=1e-10)


# --- model file and conventions -----------------------------------------------------------


def test_committed_urdf_is_up_to_date() -> None:
    committed = (model_dir() / "softdelta" / "softdelta.urdf").read_text()
    assert committed == softdelta_urdf(), (
        "urdf/softdelta/softdelta.urdf is stale: run `python -m workbench.devices.softdelta.model`."
    )


def test_plant_joint_angle_is_kinematics_q() -> None:
    d = build_softdelta_diagram(SoftDeltaConfig(robot="rigid"))
    ctx = d.plant.CreateDefaultContext()
    g = d.config.geometry
    for q in ([0.0, 0.0, 0.0], [GRASP_Q] * 3, [0.7854, -0.3, 0.2]):
        for joint, qi in zip(d.delta.arm_joints, q, strict=True):
            joint.set_angle(ctx, qi)
        e_W = np.array([f.CalcPoseInWorld(ctx).translation() for f in d.delta.elbow_frames])
        e_B = e_W - [0.0, 0.0, g.base_height]
        np.testing.assert_allclose(e_B, kin.elbow_positions(q, g), atol=1e-11)
    # q = 0: arm pi/4 below the base plane (001 §III-B)
    for joint in d.delta.arm_joints:
        joint.set_angle(ctx, 0.0)
    e0 = d.delta.elbow_frames[0].CalcPoseInWorld(ctx).translation()
    assert e0[2] - g.base_height == pytest.approx(-g.upper_arm_length * math.sin(math.pi / 4))


def test_initial_state_satisfies_constraints() -> None:
    d = build_softdelta_diagram(SoftDeltaConfig())
    ctx = d.diagram.CreateDefaultContext()
    d.set_initial_state(ctx, [0.1, -0.2, 0.3])
    assert d.constraint_violation(ctx) < 1e-9
    q, p = initial_state(d.config, GRASP_Q)
    np.testing.assert_allclose(p, kin.forward(q))


def test_non_default_geometry_builds() -> None:
    g = SoftDeltaGeometry(forearm_length=0.6)
    d = build_softdelta_diagram(SoftDeltaConfig(geometry=g))
    ctx = d.diagram.CreateDefaultContext()
    d.set_initial_state(ctx, GRASP_Q)
    assert d.constraint_violation(ctx) < 1e-9


# --- simulation -------------------------------------------------------------------------------


@pytest.mark.parametrize("robot", ["soft", "rigid"])
def test_constraints_hold_platform_at_forward_kinematics(robot: str) -> None:
    d, sim, _, worst = _settled(robot)
    ctx = sim.get_context()
    x = d.port("softdelta.plant_state").Eval(ctx)
    assert np.all(np.isfinite(x))
    q = _q(d, sim)[:3]
    p = d.port("softdelta.platform_position").Eval(ctx)
    assert np.max(np.abs(p - kin.forward(q))) < CONSTRAINT_TOL
    assert worst < CONSTRAINT_TOL  # over the whole 3 s, sampled every 0.1 s


def test_one_second_without_nan() -> None:
    for robot in ("soft", "rigid"):
        d = build_softdelta_diagram(SoftDeltaConfig(robot=robot))
        sim, _, worst = _simulate(d, 0.3, d.command(0.3), 1.0)
        assert np.all(np.isfinite(d.port("softdelta.plant_state").Eval(sim.get_context())))
        assert worst < CONSTRAINT_TOL


def test_rigid_statics_balance_gravity() -> None:
    d, sim, _, _ = _settled("rigid")
    q = _q(d, sim)[:3]
    tau = d.port("softdelta.joint_torque").Eval(sim.get_context())
    hold = d.hold_torque(q)  # -(g_arm + J^T m g), 001 §III-B eq. 4
    np.testing.assert_allclose(tau, hold, rtol=1e-3)  # 0.1 %: SAP regularisation + settling
    # PD without integral: the set-point error is tau / Kp
    np.testing.assert_allclose(GRASP_Q - q, tau / d.config.kp, atol=1e-5)


@pytest.mark.parametrize("preset", [0.0, STIFF_PRESET])
def test_soft_sag_matches_vsa_stiffness(preset: float) -> None:
    d = build_softdelta_diagram(SoftDeltaConfig(robot="soft", preset=preset))
    sim, _, worst = _simulate(d, GRASP_Q, d.command(GRASP_Q), 3.0)
    q = _q(d, sim)[:3]
    assert worst < CONSTRAINT_TOL
    q_star = _equilibrium(d, GRASP_Q, preset)  # nonlinear 001 eq. 1 vs gravity
    np.testing.assert_allclose(q, q_star, atol=2e-4)
    sag = GRASP_Q - q
    q_unloaded = float(unloaded_angle(GRASP_Q, preset, d.config.qbmove))
    print(
        f"\npreset {preset} rad: q_eq - q {sag[0]:.5f} rad, "
        f"unloaded - q {q_unloaded - q[0]:.5f} rad, platform drop "
        f"{kin.forward(np.full(3, GRASP_Q))[2] - kin.forward(q)[2]:.5f} m"
    )
    if preset > 0.0:
        # linearised: sigma dq = dtau, sigma at the unloaded motor angles
        q_rest = brentq(
            lambda x: float(spring_torque(x, GRASP_Q + preset, GRASP_Q - preset, d.config.qbmove)),
            GRASP_Q - 0.5,
            GRASP_Q + 0.5,
        )
        sigma = float(spring_stiffness(q_rest, GRASP_Q + preset, GRASP_Q - preset, d.config.qbmove))
        predicted = q_rest - d.hold_torque(q_rest)[0] / sigma
        assert q[0] == pytest.approx(predicted, abs=0.05 * abs(q_rest - predicted))


def test_rigid_tracks_a_step() -> None:
    d, _, _, _ = _settled("rigid")
    target = GRASP_Q + 0.05
    sim, _, worst = _simulate(d, GRASP_Q, d.command(target), 1.0)
    q = _q(d, sim)[:3]
    tau = d.port("softdelta.joint_torque").Eval(sim.get_context())
    np.testing.assert_allclose(q, target - tau / d.config.kp, atol=1e-4)
    assert worst < CONSTRAINT_TOL


def test_platform_force_port_unloads_the_joints() -> None:
    d = build_softdelta_diagram(SoftDeltaConfig(robot="rigid"))
    weight = (d.plant.CalcTotalMass(d.plant.CreateDefaultContext()) - 1.0) * 9.81
    # lift the platform, payload and forearm halves but not the arms: hold torque drops
    sim, _, _ = _simulate(d, GRASP_Q, d.command(GRASP_Q), 1.0, force=(0, 0, weight))
    tau = d.port("softdelta.joint_torque").Eval(sim.get_context())
    assert np.all(tau < 0.5 * d.hold_torque(GRASP_Q))


# --- bad inputs -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"robot": "floppy"}, "robot"),
        ({"gripper_mass": -0.59}, "gripper_mass"),
        ({"sensor_mass": float("nan")}, "sensor_mass"),
        ({"preset": -0.1}, "preset"),
        ({"preset": 2.0}, "preset"),
        ({"time_step": 0.0}, "time_step"),
        ({"kp": 0.0}, "kp"),
    ],
)
def test_bad_config_is_rejected(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        SoftDeltaConfig(**kwargs)


def test_out_of_range_initial_pose_is_rejected() -> None:
    with pytest.raises(ValueError, match="prismatic stops"):
        initial_state(SoftDeltaConfig(), [1.4, -1.4, -1.4])  # p_x = 0.57 m
    with pytest.raises(ValueError, match="stops"):
        initial_state(SoftDeltaConfig(), [1.6, 0.0, 0.0])
