"""Static-displacement rig of the SoftDelta: simulated restoring force vs K_C dx (001 §IV-B).

001 §IV-B estimates the force the robot exerts on a displaced object as f~ = K_C dx (eq. 7, K_C of
eq. 4) and scores it against the measured force with P_n (eq. 10) over the 9 x 9 grid. Here the
"measurement" is the simulated plant: the platform is held at p0 + dx by a stiff PD rig on its
x, y, z coordinates (``SoftDeltaConfig(displacement_rig=True)``, implicit under SAP) while the
robot holds its command, and the rig force is read once the platform is static.

Procedure (one grid node):

1. Reference pose q0 (default the grasp pose, 001 §IV-B). The command makes the robot alone
   hold its loaded weight at q0 (``SoftDeltaDiagram.hold_command``: VSA equilibria, or the PD
   set point raised by tau/Kp), so the rig force at dx = 0 is ~0.
2. Start at rest in the consistent configuration q = IK(p0 + dx) (motors at the command), rig set
   point p0 + dx, simulate ``settle_time``.
3. Measured force f(dx) = f_rig(dx) - f_rig(0): the extra external force holding the platform
   displaced (a zeroed F/T sensor). Displacement = the actual platform offset p - p0 (the rig's
   PD error, < 0.1 mm, is then not an error of the comparison).
4. Model: f~ = K_C dx with K_C of :func:`cartesian_stiffness` at q0 from the joint stiffness and
   joint torque the robot reports at dx = 0 (VSA sigma and spring torque; Kp and the PD effort
   for "rigid"): exactly the information 001 eq. 4 uses. P_n of eq. 10 on x, y.
5. The same with the arms' weight (extension, ``*_with_arms``). 001 eq. 4 treats the links as
   massless. Arm i is one body on joint i, so its gravity torque g_i(q_i) (the plant's
   generalized gravity force) enters the statics beside the spring: tau_s + g_arm + J^T f = 0.
   Eq. 4 holds unchanged with tau -> tau_s + g_arm and sigma -> sigma - dg_arm/dq (diagonal).

What the first model leaves out, and so what its P_n measures: the nonlinearity of the springs
and of the kinematics over the displacement (grows with |dx|, as 001 §IV-B reports) and the
arms' gravity; the second leaves out only the nonlinearity. Frames: B (base, z up), forces on
the platform [N].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydrake.systems.analysis import Simulator
from tqdm import tqdm

from workbench.core.arrays import readonly
from workbench.devices.softdelta import kinematics as kin
from workbench.devices.softdelta.diagram import (
    SoftDeltaConfig,
    SoftDeltaDiagram,
    build_softdelta_diagram,
)
from workbench.devices.softdelta.params.delta import GRASP_Q
from workbench.devices.softdelta.stiffness import (
    cartesian_stiffness,
    force_estimate,
    force_metric,
    grid_displacements,
)

__all__ = [
    "SETTLE_TIME",
    "DisplacementResult",
    "arm_gravity",
    "static_displacement_test",
]

#: [s] simulated time per node: the slowest mode (soft arms on the stiff rig, arm damping
#: 0.3 N m s/rad) decays in < 0.2 s; 0.6 s leaves the force constant to < 1 mN (tested).
SETTLE_TIME = 0.6


@dataclass(frozen=True)
class DisplacementResult:
    """Static-displacement comparison over N nodes (frame B, forces on the platform).

    Attributes:
        robot: "soft" or "rigid". preset: [rad] VSA preset (soft).
        q0: [rad] (3,) reference joint angles. p0: [m] (3,) reference platform position.
        command: (6,) the robot command held ("equilibrium_preset" or "desired_state").
        commanded: [m] (N, 3) requested offsets. displacement: [m] (N, 3) actual p - p0.
        measured: [N] (N, 3) f_rig(dx) - f_rig(0). estimated: [N] (N, 3) K_C dx (001 eq. 7).
        metric: [N] (N,) P_n of 001 eq. 10. stiffness: [N/m] (3, 3) K_C at q0.
        estimated_with_arms, metric_with_arms, stiffness_with_arms: the same with the arms'
            gravity folded into the joint terms (step 5 of the module docstring).
        arm_gravity_torque: [N m] (3,) g_arm at q0. arm_gravity_stiffness: [N m/rad] (3,)
            -dg_arm/dq at q0 (the arms' weight adds to the springs' sigma).
        joint_stiffness: [N m/rad] (3,) sigma at dx = 0. joint_torque: [N m] (3,) tau at dx = 0.
        reference_force: [N] (3,) f_rig(0). settling: [N] (N,) |f(t_end) - f(t_end - 0.1 s)|.
    """

    robot: str
    preset: float
    q0: NDArray[np.float64]
    p0: NDArray[np.float64]
    command: NDArray[np.float64]
    commanded: NDArray[np.float64]
    displacement: NDArray[np.float64]
    measured: NDArray[np.float64]
    estimated: NDArray[np.float64]
    metric: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    joint_stiffness: NDArray[np.float64]
    joint_torque: NDArray[np.float64]
    reference_force: NDArray[np.float64]
    settling: NDArray[np.float64]
    estimated_with_arms: NDArray[np.float64]
    metric_with_arms: NDArray[np.float64]
    stiffness_with_arms: NDArray[np.float64]
    arm_gravity_torque: NDArray[np.float64]
    arm_gravity_stiffness: NDArray[np.float64]

    @property
    def distance(self) -> NDArray[np.float64]:
        """[m] (N,) |dx| in the x-y plane (the grid's radial offset)."""
        return np.hypot(self.commanded[:, 0], self.commanded[:, 1])


def arm_gravity(delta: SoftDeltaDiagram, q: ArrayLike) -> tuple[NDArray, NDArray]:
    """(g_arm [N m], -dg_arm/dq [N m/rad]) of the three arms at joint angles ``q`` [rad]: the
    plant's generalized gravity force on each arm joint (each depends on its own q_i only) and
    its central difference (step 1e-5 rad, error ~1e-10 N m/rad)."""
    q_arm = np.array(np.broadcast_to(np.asarray(q, dtype=float), (3,)))
    plant = delta.plant
    context = plant.CreateDefaultContext()
    step = 1e-5

    def g_at(x: NDArray) -> NDArray:
        for joint, xi in zip(delta.delta.arm_joints, x, strict=True):
            joint.set_angle(context, float(xi))
        tau_g = plant.CalcGravityGeneralizedForces(context)
        return np.array([tau_g[j.velocity_start()] for j in delta.delta.arm_joints])

    return g_at(q_arm), -(g_at(q_arm + step) - g_at(q_arm - step)) / (2 * step)


def _settle(
    delta: SoftDeltaDiagram,
    command: NDArray,
    q0: NDArray,
    p0: NDArray,
    dx: NDArray,
    settle_time: float,
) -> tuple[NDArray, NDArray, NDArray, NDArray, float]:
    """(rig force [N], actual displacement [m], sigma, tau, settling [N]) at offset dx."""
    p_target = p0 + dx
    q_start = q0 if not np.any(dx) else kin.inverse(p_target, delta.config.geometry)
    simulator = Simulator(delta.diagram)
    context = simulator.get_mutable_context()
    delta.set_initial_state(context, q_start)
    if delta.vsa is not None:
        q_eq, pre = command[0::2], command[1::2]
        theta = np.column_stack([q_eq + pre, q_eq - pre]).ravel()
        delta.vsa.set_motor_angles(delta.vsa.GetMyMutableContextFromRoot(context), theta)
    name = "equilibrium_preset" if delta.vsa is not None else "desired_state"
    delta.diagram.GetInputPort(name).FixValue(context, command)
    delta.diagram.GetInputPort("platform_force").FixValue(context, np.zeros(3))
    delta.diagram.GetInputPort("rig_position").FixValue(context, p_target)
    simulator.Initialize()
    simulator.AdvanceTo(settle_time - 0.1)
    f_before = delta.port("rig_force").Eval(context).copy()
    simulator.AdvanceTo(settle_time)
    force = delta.port("rig_force").Eval(context).copy()
    p = delta.port("platform_position").Eval(context)
    sigma = delta.port("joint_stiffness").Eval(context).copy()
    tau = delta.port("joint_torque").Eval(context).copy()
    return force, p - p0, sigma, tau, float(np.linalg.norm(force - f_before))


def static_displacement_test(
    config: SoftDeltaConfig | None = None,
    displacements: ArrayLike | None = None,
    *,
    q0: ArrayLike = GRASP_Q,
    settle_time: float = SETTLE_TIME,
    progress: bool = False,
) -> DisplacementResult:
    """Displace the platform statically by each offset [m] from the pose ``q0`` [rad] and
    compare the simulated restoring force with K_C dx (001 eqs. 4, 7, 10).

    Args:
        config: the robot (``displacement_rig`` is switched on here). Default: soft, preset 0
            (the grid benchmark's setting, 001 §IV-A).
        displacements: (N, 3) [m] offsets; default the 9 x 9 grid, 10 mm (001 §IV-A.1).
        q0: [rad] reference joint angles (scalar = all legs).
        settle_time: [s] simulated time per node, >= 0.2 s.
        progress: show a progress bar over the nodes.

    Raises:
        ValueError: bad shapes or values; UnreachablePose / SingularPose from the kinematics.
    """
    config = SoftDeltaConfig() if config is None else config
    config = replace(config, displacement_rig=True)
    dxs = grid_displacements() if displacements is None else np.asarray(displacements, float)
    if dxs.ndim != 2 or dxs.shape[1] != 3 or dxs.shape[0] < 1 or not np.all(np.isfinite(dxs)):
        raise ValueError(
            f"displacements must be a finite (N, 3) array [m], N >= 1; got shape {dxs.shape}."
        )
    if not (math.isfinite(settle_time) and settle_time >= 0.2):
        raise ValueError(f"settle_time = {settle_time!r} s must be finite and >= 0.2 s.")
    q_ref = np.array(np.broadcast_to(np.asarray(q0, dtype=float), (3,)))
    delta = build_softdelta_diagram(config)
    p0 = kin.forward(q_ref, config.geometry)
    kin.inverse(p0 + dxs, config.geometry)  # every node reachable, before any simulation
    command = delta.hold_command(q_ref)
    f_ref, _, sigma, tau, _ = _settle(delta, command, q_ref, p0, np.zeros(3), settle_time)
    k_c = cartesian_stiffness(q_ref, sigma, tau, config.geometry).K
    g_arm, k_arm = arm_gravity(delta, q_ref)
    k_arms = cartesian_stiffness(q_ref, sigma + k_arm, tau + g_arm, config.geometry).K
    forces, actual, settling = [], [], []
    for dx in tqdm(
        dxs,
        desc=f"static displacement ({config.robot}, preset {config.preset:g} rad)",
        disable=not progress,
    ):
        f, d, _, _, s = _settle(delta, command, q_ref, p0, dx, settle_time)
        forces.append(f - f_ref)
        actual.append(d)
        settling.append(s)
    measured, displacement = np.array(forces), np.array(actual)
    estimated = force_estimate(k_c, displacement)
    estimated_arms = force_estimate(k_arms, displacement)
    return DisplacementResult(
        robot=config.robot,
        preset=config.preset,
        q0=readonly(q_ref),
        p0=readonly(p0),
        command=readonly(command),
        commanded=readonly(dxs.copy()),
        displacement=readonly(displacement),
        measured=readonly(measured),
        estimated=readonly(estimated),
        metric=readonly(force_metric(estimated, measured)),
        stiffness=readonly(np.array(k_c)),
        joint_stiffness=readonly(sigma),
        joint_torque=readonly(tau),
        reference_force=readonly(f_ref),
        settling=readonly(np.array(settling)),
        estimated_with_arms=readonly(estimated_arms),
        metric_with_arms=readonly(force_metric(estimated_arms, measured)),
        stiffness_with_arms=readonly(np.array(k_arms)),
        arm_gravity_torque=readonly(g_arm),
        arm_gravity_stiffness=readonly(k_arm),
    )
