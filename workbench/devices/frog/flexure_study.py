"""The flexure characterisation protocol of 004 §II-B on the virtual torsion tester.

Identify a 5-branch Maxwell flexure from a chirp (:func:`~workbench.devices.frog.maxwell_id.
identify_maxwell`), validate it on an independent pi/4 step over 500 s (MSE, 004 §II-B) and find
the end of the linear steady-state range on a staircase (004 Fig. 3b). Each test draws its own
noise: seeds ``seed``, ``seed + 1``, ``seed + 2``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from workbench.devices.frog.maxwell_id import (
    LinearityFit,
    MaxwellFit,
    identify_maxwell,
    linearity_limit,
    mean_squared_error,
    quasi_static_time_constant,
)
from workbench.devices.frog.rigs.torsion_tester import (
    ChirpSignal,
    StaircaseRecord,
    StaircaseSignal,
    StepSignal,
    TorsionRecord,
    TorsionTester,
)

__all__ = ["FlexureCharacterisation", "characterise_flexure"]


@dataclass(frozen=True)
class FlexureCharacterisation:
    """Results of :func:`characterise_flexure`.

    Attributes:
        chirp, step: the torsion records (measured torque with noise) [s, rad, N m].
        fit: the identification from the chirp.
        chirp_model, step_model: [N m] the identified model's torque on each record.
        mse: [N^2 m^2] step MSE, measured vs identified (004 §II-B: 1.2e-5).
        model_mse: [N^2 m^2] step MSE, noise-free truth vs identified (the model error alone).
        stair: the staircase record; linear: its linear-range fit [rad, N m/rad].
        tau_quasi_static: [s] the second-largest active identified time constant.
        tau_quasi_static_std: its Cramer-Rao relative std (NaN if not an identified branch).
    """

    chirp: TorsionRecord
    fit: MaxwellFit
    chirp_model: np.ndarray
    step: TorsionRecord
    step_model: np.ndarray
    mse: float
    model_mse: float
    stair: StaircaseRecord
    linear: LinearityFit
    tau_quasi_static: float
    tau_quasi_static_std: float


def characterise_flexure(
    tester: TorsionTester,
    chirp_signal: ChirpSignal,
    stair_signal: StaircaseSignal,
    *,
    seed: int,
    starts: int,
) -> FlexureCharacterisation:
    """Chirp identification (``starts`` seeded starts), step validation, staircase linearity."""
    chirp = tester.run_chirp(chirp_signal, seed=seed)
    fit = identify_maxwell(chirp.time, chirp.angle, chirp.torque, starts=starts, seed=seed)
    chirp_model = tester.simulate(chirp.angle, params=fit.params)
    step = tester.run_step(StepSignal(), seed=seed + 1)
    step_model = tester.simulate(step.angle, params=fit.params, relaxed_at=0.0)
    stair = tester.run_staircase(stair_signal, seed=seed + 2)
    tau_qs = quasi_static_time_constant(fit.params)
    qs_index = fit.params.tau_branch.index(tau_qs) if tau_qs in fit.params.tau_branch else None
    return FlexureCharacterisation(
        chirp=chirp,
        fit=fit,
        chirp_model=chirp_model,
        step=step,
        step_model=step_model,
        mse=mean_squared_error(step.torque, step_model),
        model_mse=mean_squared_error(step.torque_true, step_model),
        stair=stair,
        linear=linearity_limit(stair.angles, stair.torque),
        tau_quasi_static=tau_qs,
        tau_quasi_static_std=math.nan
        if qs_index is None
        else fit.relative_std[f"tau_{qs_index + 1}"],
    )
