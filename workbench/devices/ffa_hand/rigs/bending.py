"""The FFA bending-angle rig (000 §Performance, Fig. 2, Fig. 8A), virtual, on the static model.

000 clamps the actuator, photographs its tip line at 0-120 kPa in 30 kPa steps (three samples,
averaged) and prints 112.33 +- 3.95 deg at 0 kPa, 166.39 deg at 75 kPa (the maximum) and
157.76 +- 8.86 deg at 120 kPa (:data:`PAPER_BENDING_ANGLE`; 30, 60, 90 kPa are not printed).
:func:`bending_rig` reads the model's angle plus Gaussian noise (``noise_deg``, ASSUMPTION the
printed 0 kPa spread) ``samples`` times per pressure; the model is calibrated on the printed
points, so 30/60/90 kPa are its predictions. :func:`drake_settle` checks the model against the
URDF chain settled in a SAP plant (gravity off, the joint torque exactly
:func:`~workbench.devices.ffa_hand.finger_model.joint_torque`) within :data:`SETTLE_TOLERANCE`.
The rig and the check in detail: ``urdf/ffa_hand/README.md``, "Bending rig".
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from workbench.core.models import make_parser
from workbench.devices.ffa_hand.finger_model import (
    DEFAULT_FINGER,
    actuator_names,
    bending_angle,
    check_pressure,
    ffa_urdf,
    tip_position,
)
from workbench.devices.ffa_hand.params.actuator import FFAParams, FingerType, segment_count

__all__ = [
    "DEFAULT_NOISE_DEG",
    "DEFAULT_PRESSURES",
    "PAPER_BENDING_ANGLE",
    "SETTLE_TOLERANCE",
    "BendingRigResult",
    "DrakeSettleResult",
    "bending_rig",
    "drake_settle",
]

_DEG = math.pi / 180.0
#: [Pa] the rig's pressures: 0-120 kPa in 30 kPa steps (000 §Performance).
DEFAULT_PRESSURES: tuple[float, ...] = (0.0, 30e3, 60e3, 90e3, 120e3)
#: [deg] default reading noise: the printed 0 kPa spread (000 §Performance).
DEFAULT_NOISE_DEG = 3.95
#: [rad] |Drake settled angle - static model| allowed: 0.01 deg (settle to e^-25 of the start).
SETTLE_TOLERANCE = 0.01 * _DEG
#: [Pa] -> ([rad] mean, [rad] spread or NaN): the printed bending angles only (000 §Performance).
PAPER_BENDING_ANGLE: dict[float, tuple[float, float]] = {
    0.0: (112.33 * _DEG, 3.95 * _DEG),
    75e3: (166.39 * _DEG, math.nan),
    120e3: (157.76 * _DEG, 8.86 * _DEG),
}


@dataclass(frozen=True)
class BendingRigResult:
    """Readings of the virtual bending rig (angles in rad, pressures in Pa).

    Attributes:
        pressures: (P,) gauge pressures.
        samples: (P, S) noisy readings.
        mean, std: (P,) mean and sample standard deviation (ddof = 1; 0 for one sample).
        model: (P,) the noise-free model angle.
        paper_mean, paper_std: (P,) printed values, NaN where 000 prints none.
        seed, noise: the seed and the noise standard deviation [rad].
    """

    pressures: np.ndarray
    samples: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    model: np.ndarray
    paper_mean: np.ndarray
    paper_std: np.ndarray
    seed: int
    noise: float


def bending_rig(
    params: FFAParams | None = None,
    pressures: Sequence[float] = DEFAULT_PRESSURES,
    samples: int = 3,
    seed: int = 0,
    noise_deg: float = DEFAULT_NOISE_DEG,
    finger: str | FingerType = DEFAULT_FINGER,
) -> BendingRigResult:
    """Run the virtual bending rig: ``samples`` noisy readings per pressure (README "Bending rig").

    Raises:
        ValueError: for pressures outside [0, max_pressure], samples < 1 or noise_deg < 0.
    """
    p_ = FFAParams() if params is None else params
    p = check_pressure(p_, np.atleast_1d(np.asarray(pressures, dtype=float)))
    if p.ndim != 1 or p.size == 0:
        raise ValueError(f"pressures must be a non-empty 1-D sequence [Pa], got shape {p.shape}.")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise ValueError(f"samples = {samples!r} must be an integer >= 1 (000 used 3).")
    if not (math.isfinite(noise_deg) and noise_deg >= 0.0):
        raise ValueError(f"noise_deg = {noise_deg!r} deg must be finite and >= 0.")
    noise = noise_deg * _DEG
    model = bending_angle(p_, p, finger)
    rng = np.random.default_rng(seed)
    readings = model[:, None] + noise * rng.standard_normal((p.size, int(samples)))
    std = readings.std(axis=1, ddof=1) if samples > 1 else np.zeros(p.size)
    paper = [PAPER_BENDING_ANGLE.get(float(x), (math.nan, math.nan)) for x in p]
    return BendingRigResult(
        pressures=p,
        samples=readings,
        mean=readings.mean(axis=1),
        std=std,
        model=model,
        paper_mean=np.array([m for m, _ in paper]),
        paper_std=np.array([s for _, s in paper]),
        seed=seed,
        noise=noise,
    )


@dataclass(frozen=True)
class DrakeSettleResult:
    """Settled Drake chain vs. the static model, per pressure (rad, m, Pa).

    Attributes:
        pressures: (P,).
        tip_angle: (P,) tip-line angle from the tip frame's pose (unwrapped).
        joint_sum: (P,) sum of the settled joint angles.
        joint_angles: (P, N) settled joint angles.
        tip_position: (P, 3) p_FoT_F from Drake.
        model_angle: (P,) :func:`bending_angle`.
        model_tip_position: (P, 3) :func:`tip_position`.
        max_speed: (P,) largest |joint velocity| at the end [rad/s] (settled: ~0).
    """

    pressures: np.ndarray
    tip_angle: np.ndarray
    joint_sum: np.ndarray
    joint_angles: np.ndarray
    tip_position: np.ndarray
    model_angle: np.ndarray
    model_tip_position: np.ndarray
    max_speed: np.ndarray

    @property
    def max_angle_error(self) -> float:
        """[rad] the largest |tip_angle - model_angle|."""
        return float(np.max(np.abs(self.tip_angle - self.model_angle)))


def _settle_one(
    params: FFAParams, finger: str | FingerType, p: float, time_step: float, settle_time: float
) -> tuple[float, np.ndarray, np.ndarray, float]:
    cal = params.calibration()
    n = segment_count(params, finger)
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=time_step, discrete_contact_approximation="sap"), builder
    )
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])  # no-load model
    (model,) = make_parser(plant).AddModelsFromString(ffa_urdf(params, finger), "urdf")
    base = plant.GetFrameByName("base", model)
    plant.WeldFrames(plant.world_frame(), base)
    k_eff = cal.stiffness + cal.stiffening * max(p - cal.onset_pressure, 0.0)
    for name in actuator_names(params, finger):
        plant.GetJointActuatorByName(name, model).set_controller_gains(
            PdControllerGains(p=k_eff, d=0.0)
        )
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    feed_forward = cal.torque_per_pressure * p + cal.stiffness * cal.rest_angle
    plant.get_actuation_input_port(model).FixValue(plant_context, np.full(n, feed_forward))
    plant.get_desired_state_input_port(model).FixValue(plant_context, np.zeros(2 * n))
    plant.SetPositions(plant_context, model, np.full(n, cal.rest_angle))
    simulator = Simulator(diagram, context)
    simulator.AdvanceTo(settle_time)
    q = plant.GetPositions(plant_context, model)
    v = plant.GetVelocities(plant_context, model)
    X_BT = plant.CalcRelativeTransform(plant_context, base, plant.GetFrameByName("tip", model))
    r = X_BT.rotation().matrix()
    angle = math.atan2(r[0, 2], r[2, 2])
    angle += 2 * math.pi * round((float(q.sum()) - angle) / (2 * math.pi))
    return angle, q, X_BT.translation(), float(np.max(np.abs(v)))


def drake_settle(
    params: FFAParams | None = None,
    pressures: Sequence[float] = DEFAULT_PRESSURES,
    finger: str | FingerType = DEFAULT_FINGER,
    time_step: float = 1e-3,
    settle_time: float = 0.5,
) -> DrakeSettleResult:
    """Settle the Drake URDF chain at each pressure under the model's joint torques (module
    docstring) and return it beside the static model.

    Args:
        params: the actuator (default :class:`FFAParams`).
        pressures: [Pa] gauge pressures in [0, max_pressure].
        finger: Table 1 finger type.
        time_step: [s] discrete SAP step.
        settle_time: [s] simulated time per pressure; 0.5 s = 25 relaxation times of 20 ms.
    """
    p_ = FFAParams() if params is None else params
    p = check_pressure(p_, np.atleast_1d(np.asarray(pressures, dtype=float)))
    if not (math.isfinite(time_step) and time_step > 0):
        raise ValueError(f"time_step = {time_step!r} s must be finite and > 0 (e.g. 1e-3 s).")
    if not (math.isfinite(settle_time) and settle_time > 0):
        raise ValueError(f"settle_time = {settle_time!r} s must be finite and > 0 (e.g. 0.5 s).")
    runs = [_settle_one(p_, finger, float(x), time_step, settle_time) for x in p]
    return DrakeSettleResult(
        pressures=p,
        tip_angle=np.array([r[0] for r in runs]),
        joint_sum=np.array([float(r[1].sum()) for r in runs]),
        joint_angles=np.array([r[1] for r in runs]),
        tip_position=np.array([r[2] for r in runs]),
        model_angle=bending_angle(p_, p, finger),
        model_tip_position=tip_position(p_, p, finger),
        max_speed=np.array([r[3] for r in runs]),
    )
