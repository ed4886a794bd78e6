"""Static-displacement rig of the SoftDelta: simulated restoring force vs K_C dx (001 §IV-B).

001 §IV-B estimates the force the robot exerts on a displaced object as f~ = K_C dx (eq. 7, K_C of
eq. 4) and scores it against the measured force with P_n (eq. 10) over the 9 x 9 grid. Here the
"measurement" is the simulated plant: :class:`DisplacementRig` holds the platform at p0 + dx with
stiff PD actuators on its x, y, z coordinates (implicit under SAP, settings in
:class:`DisplacementRigConfig`) while the robot holds its command, and the rig force is read once
the platform is static. The force is f(dx) = f_rig(dx) - f_rig(0) (a zeroed F/T sensor), the
displacement the actual platform offset p - p0, the model f~ = K_C dx with K_C of
:func:`cartesian_stiffness` at q0 from the joint stiffness and torque the robot reports at
dx = 0: exactly the information 001 eq. 4 uses. A second model folds the arms' weight into the
joint terms (``*_with_arms``: tau -> tau_s + g_arm, sigma -> sigma - dg_arm/dq), which 001 eq. 4
leaves out. Procedure and what each P_n measures: ``urdf/softdelta/README.md``, section
"Static-displacement rig". Frames: B (base, z up), forces on the platform [N].
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain, Multiplexer
from tqdm import tqdm

from workbench.core.arrays import readonly
from workbench.core.quantity import part, quantity, validate
from workbench.devices.softdelta import kinematics as kin
from workbench.devices.softdelta.diagram import (
    SoftDeltaConfig,
    SoftDeltaDiagram,
    SoftDeltaHandles,
    SoftDeltaPorts,
    actuator_rows,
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
    "DisplacementRig",
    "DisplacementRigConfig",
    "arm_gravity",
    "build_displacement_diagram",
    "displacement_table",
    "static_displacement_test",
]

#: [s] simulated time per node: the slowest mode (soft arms on the stiff rig, arm damping
#: 0.3 N m s/rad) decays in < 0.2 s; 0.6 s leaves the force constant to < 1 mN (tested).
SETTLE_TIME = 0.6


@dataclass(frozen=True)
class DisplacementRigConfig:
    """What the static-displacement test does to the platform (SI units).

    Attributes:
        stiffness: [N/m] PD proportional gain of the rig on each platform coordinate.
        damping: [N s/m] PD derivative gain of the rig.
    """

    stiffness: float = quantity(
        1e5,
        unit="N/m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: 0.1 mm error at 10 N (the error does not matter: the rig reports the "
        "actual position)",
    )
    damping: float = quantity(
        1e3,
        unit="N s/m",
        low=0.0,
        low_open=True,
        source="ASSUMPTION: ~1.6x critical for the ~1 kg platform + payload + reflected arm "
        "inertia (2 sqrt(1e5 * 1) = 632)",
    )

    def __post_init__(self) -> None:
        validate(self)


@dataclass(frozen=True)
class DisplacementRig:
    """The rig as a :class:`~workbench.devices.softdelta.diagram.SoftDeltaRig` hook: PD
    JointActuators on the platform's x, y, z coordinates (implicit under SAP), exported input
    "displacement_rig.position" (3) p_BoPo_B set point [m] and output "displacement_rig.force"
    (3) [N], the force the rig applies on the platform, expressed in B (= W up to the base
    offset)."""

    config: DisplacementRigConfig = part(DisplacementRigConfig)

    def __post_init__(self) -> None:
        validate(self)

    def add_to_plant(self, plant: MultibodyPlant, delta: SoftDeltaHandles) -> None:
        """Before Finalize: one PD actuator ``platform_{x,y,z}_rig`` per platform coordinate."""
        gains = PdControllerGains(p=self.config.stiffness, d=self.config.damping)
        for joint in delta.platform_joints:
            plant.AddJointActuator(f"{joint.name()}_rig", joint).set_controller_gains(gains)

    def wire(
        self,
        builder: DiagramBuilder,
        plant: MultibodyPlant,
        delta: SoftDeltaHandles,
        ports: SoftDeltaPorts,
    ) -> SoftDeltaPorts:
        """After Finalize: the instance's desired state from the rig set point (and, rigid, the
        robot's "softdelta.desired_state"), and the rig force output.

        The instance's desired state is (q_d, v_d) over its actuators in index order (arms, then
        the rig): the rig's q_d = set point, v_d = 0; the arms' entries carry the rigid robot's
        (q_d, v_d) or zeros (soft: those actuators have no PD gains).
        """
        rigid = "softdelta.desired_state" in ports.inputs
        indices = plant.GetJointActuatorIndices(delta.model_instance)
        n = len(indices)
        slot = {int(plant.get_joint_actuator(i).joint().index()): k for k, i in enumerate(indices)}
        arm_slots = [slot[int(j.index())] for j in delta.arm_joints]
        rig_slots = [slot[int(j.index())] for j in delta.platform_joints]
        gain = np.zeros((2 * n, 9 if rigid else 3))
        rig_col = 6 if rigid else 0
        for k, s_ in enumerate(rig_slots):
            gain[s_, rig_col + k] = 1.0
        if rigid:
            for k, s_ in enumerate(arm_slots):
                gain[s_, k] = 1.0  # q_d of the arms
                gain[n + s_, 3 + k] = 1.0  # v_d of the arms
        mapper = builder.AddNamedSystem("rig_desired_state", MatrixGain(gain))
        builder.Connect(
            mapper.get_output_port(), plant.get_desired_state_input_port(delta.model_instance)
        )
        inputs = dict(ports.inputs)
        if rigid:
            mux = builder.AddNamedSystem("rig_mux", Multiplexer([6, 3]))
            builder.Connect(mux.get_output_port(), mapper.get_input_port())
            inputs["softdelta.desired_state"] = mux.get_input_port(0)
            inputs["displacement_rig.position"] = mux.get_input_port(1)
        else:
            inputs["displacement_rig.position"] = mapper.get_input_port()
        rows = actuator_rows(plant, delta.platform_joints)
        force = builder.AddNamedSystem(
            "rig_force_selector", MatrixGain(np.eye(plant.num_actuators())[rows])
        )
        builder.Connect(plant.get_net_actuation_output_port(), force.get_input_port())
        outputs = {**ports.outputs, "displacement_rig.force": force.get_output_port()}
        return SoftDeltaPorts(inputs=inputs, outputs=outputs, vsa=ports.vsa)


def build_displacement_diagram(
    config: SoftDeltaConfig | None = None, rig: DisplacementRigConfig | None = None
) -> SoftDeltaDiagram:
    """The SoftDelta diagram with the displacement rig built in (:class:`DisplacementRig`)."""
    rig = DisplacementRigConfig() if rig is None else rig
    return build_softdelta_diagram(config, rig=DisplacementRig(rig))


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
            gravity folded into the joint terms (module docstring).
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
    delta.diagram.GetInputPort(f"softdelta.{name}").FixValue(context, command)
    delta.diagram.GetInputPort("softdelta.platform_force").FixValue(context, np.zeros(3))
    delta.diagram.GetInputPort("displacement_rig.position").FixValue(context, p_target)
    simulator.Initialize()
    simulator.AdvanceTo(settle_time - 0.1)
    f_before = delta.port("displacement_rig.force").Eval(context).copy()
    simulator.AdvanceTo(settle_time)
    force = delta.port("displacement_rig.force").Eval(context).copy()
    p = delta.port("softdelta.platform_position").Eval(context)
    sigma = delta.port("softdelta.joint_stiffness").Eval(context).copy()
    tau = delta.port("softdelta.joint_torque").Eval(context).copy()
    return force, p - p0, sigma, tau, float(np.linalg.norm(force - f_before))


def static_displacement_test(
    config: SoftDeltaConfig | None = None,
    displacements: ArrayLike | None = None,
    *,
    q0: ArrayLike = GRASP_Q,
    settle_time: float = SETTLE_TIME,
    progress: bool = False,
    rig: DisplacementRigConfig | None = None,
) -> DisplacementResult:
    """Displace the platform statically by each offset [m] from the pose ``q0`` [rad] and
    compare the simulated restoring force with K_C dx (001 eqs. 4, 7, 10).

    Args:
        config: the robot. Default: soft, preset 0 (the grid benchmark's setting, 001 §IV-A).
        displacements: (N, 3) [m] offsets; default the 9 x 9 grid, 10 mm (001 §IV-A.1).
        q0: [rad] reference joint angles (scalar = all legs).
        settle_time: [s] simulated time per node, >= 0.2 s.
        progress: show a progress bar over the nodes.
        rig: the rig's PD gains (default :class:`DisplacementRigConfig`).

    Raises:
        ValueError: bad shapes or values; UnreachablePose / SingularPose from the kinematics.
    """
    config = SoftDeltaConfig() if config is None else config
    dxs = grid_displacements() if displacements is None else np.asarray(displacements, float)
    if dxs.ndim != 2 or dxs.shape[1] != 3 or dxs.shape[0] < 1 or not np.all(np.isfinite(dxs)):
        raise ValueError(
            f"displacements must be a finite (N, 3) array [m], N >= 1; got shape {dxs.shape}."
        )
    if not (math.isfinite(settle_time) and settle_time >= 0.2):
        raise ValueError(f"settle_time = {settle_time!r} s must be finite and >= 0.2 s.")
    q_ref = np.array(np.broadcast_to(np.asarray(q0, dtype=float), (3,)))
    delta = build_displacement_diagram(config, rig)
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


def displacement_table(results: Mapping[str, DisplacementResult]) -> pd.DataFrame:
    """One row per (result name, node): commanded offset and |dx| [mm], measured force [N],
    K_C dx [N] (x, y) and P_n [N] of both models (001 eq. 10)."""
    rows = []
    for name, r in results.items():
        for n in range(len(r.commanded)):
            rows.append(
                {
                    "preset": name,
                    "dx_mm": r.commanded[n, 0] * 1e3,
                    "dy_mm": r.commanded[n, 1] * 1e3,
                    "distance_mm": r.distance[n] * 1e3,
                    "measured_fx_N": r.measured[n, 0],
                    "measured_fy_N": r.measured[n, 1],
                    "measured_fz_N": r.measured[n, 2],
                    "estimated_fx_N": r.estimated[n, 0],
                    "estimated_fy_N": r.estimated[n, 1],
                    "P_n_N": r.metric[n],
                    "P_n_with_arms_N": r.metric_with_arms[n],
                }
            )
    return pd.DataFrame(rows)
