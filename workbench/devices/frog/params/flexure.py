"""FROG flexure parameters: a generalized-Maxwell viscoelastic joint (004 §II-B, Fig. 3).

Source: ``004_b9dc77b1b7853f0a.txt`` §II-B, which fits five time constants to chirp data but
prints no fitted numbers: every default below is an ASSUMPTION chosen to agree with what it does
print (urdf/frog/README.md, "Flexure defaults"). Model (one joint, angle q, rest angle q_r,
branch dashpot positions x_i), 004 §II-B [23]:

    tau_flexure = -k_eq (q - q_r) - tau_knee(q - q_r) - sum_i k_i (q - x_i)
    tau_i dx_i/dt = q - x_i
    tau_knee(d) = k_knee * sign(d) * max(|d| - knee_angle, 0)^2     (elastomer stiffening)

Step response from relaxed: tau(t) = -(k_eq + sum_i k_i exp(-t/tau_i)) q0 (below the knee).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass

import numpy as np

from workbench.core.quantity import quantity, relation, validate, vector

N_BRANCHES = 5  # 004 §II-B: "a Generalized Maxwell model [23] with five time constants"

_K_RANGE = (0.0, 100.0)  # [N m/rad] open at 0: a branch must stiffen the joint
_TAU_RANGE = (1e-4, 1e5)  # [s]

# ASSUMPTION: branch stiffnesses [N m/rad]. Instantaneous stiffness k_eq + sum k_i = 0.137 N m/rad,
# relaxing to k_eq = 0.06 (56 % stress relaxation, "significant", 004 §II-B). Cross-check with the
# circular-notch formula k ~ 2 E b t^2.5 / (9 pi sqrt(r)) (Paros-Weisbord): b = 15 mm, t = 4.3 mm,
# r = 6 mm and E ~ 7 MPa (Shore 72A) give ~0.12 N m/rad, the same order. A 5 s closing to 1 rad
# then needs ~0.085 N m, i.e. 2.7 N at l1 = 31 mm: 27 % of the 10 N hard-grasp tension (004 §II-E).
FROG_K_BRANCH: tuple[float, ...] = (0.020, 0.015, 0.012, 0.010, 0.020)
# ASSUMPTION: time constants [s]. Four below 5/3 s (004 §II-B: closing period 5 s "more than 3 times
# larger than all but the largest time constant"), largest 100 s (500 s "roughly 5x the longest").
FROG_TAU_BRANCH: tuple[float, ...] = (0.15, 0.35, 0.70, 1.20, 100.0)


@dataclass(frozen=True)
class MaxwellParams:
    """Generalized-Maxwell flexure joint (SI units), 004 §II-B.

    Attributes:
        k_eq: [N m/rad] equilibrium (fully relaxed) stiffness.
        k_branch: [N m/rad] stiffness of each Maxwell branch (5 values, > 0).
        tau_branch: [s] time constant of each branch (5 values, > 0, strictly increasing).
        rest_angle: [rad] angle at which the equilibrium spring is unloaded.
        knee_angle: [rad] deflection |q - q_r| above which the equilibrium branch stiffens.
        knee_stiffening: [N m/rad^2] coefficient of the quadratic stiffening above the knee.
    """

    # ASSUMPTION: relaxed stiffness chosen with the branches above (see FROG_K_BRANCH).
    k_eq: float = quantity(
        0.06,
        unit="N m/rad",
        low=0.0,
        high=100.0,
        low_open=True,
        source="ASSUMPTION: 004 §II-B/§II-E (~0.09 N m at 1 rad after a 5 s closing)",
    )
    k_branch: tuple[float, ...] = vector(
        FROG_K_BRANCH,
        unit="N m/rad",
        length=N_BRANCHES,
        low=_K_RANGE[0],
        high=_K_RANGE[1],
        low_open=True,
        source="ASSUMPTION: 004 §II-B/§II-E (see FROG_K_BRANCH); 5 branches, 004 §II-B",
    )
    tau_branch: tuple[float, ...] = vector(
        FROG_TAU_BRANCH,
        unit="s",
        length=N_BRANCHES,
        low=_TAU_RANGE[0],
        high=_TAU_RANGE[1],
        low_open=True,
        source="ASSUMPTION: 004 §II-B closing-period bounds (see FROG_TAU_BRANCH)",
    )
    rest_angle: float = quantity(
        0.0,
        unit="rad",
        low=-math.pi,
        high=math.pi,
        source="ASSUMPTION: flexure printed straight (unloaded at 0)",
    )
    # ASSUMPTION: the knee is where 004 Fig. 3b stops being linear ("until 1.25 radians").
    knee_angle: float = quantity(
        1.25, unit="rad", low=0.0, high=math.pi, low_open=True, source="004 §II-B, Fig. 3b"
    )
    # ASSUMPTION: stiffening, not softening (the text says only "nonlinear ... because of the
    # elastomeric material"); 0.5 N m/rad^2 lifts the steady torque 2 % above the line at 1.31 rad
    # and 64 % at 1.6 rad. Set 0 for a linear flexure.
    knee_stiffening: float = quantity(
        0.5,
        unit="N m/rad^2",
        low=0.0,
        high=100.0,
        source="ASSUMPTION: shape of 004 Fig. 3b beyond 1.25 rad not printed",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _time_constants_increase(self) -> str | None:
        tau = self.tau_branch
        if any(b <= a for a, b in itertools.pairwise(tau)):
            return (
                f"tau_branch = {tau!r} s must be strictly increasing (sort the branches by time "
                f"constant, each in ({_TAU_RANGE[0]:g}, {_TAU_RANGE[1]:g}] s)."
            )
        return None

    @property
    def instantaneous_stiffness(self) -> float:
        """[N m/rad] k_eq + sum k_i: the stiffness against a step (below the knee)."""
        return self.k_eq + sum(self.k_branch)

    def knee_torque(self, angle: float | np.ndarray) -> float | np.ndarray:
        """[N m] stiffening torque k_knee sign(d) max(|d| - knee, 0)^2, d = angle - rest_angle."""
        d = np.asarray(angle, dtype=float) - self.rest_angle
        excess = np.maximum(np.abs(d) - self.knee_angle, 0.0)
        out = self.knee_stiffening * np.sign(d) * excess**2
        return float(out) if out.ndim == 0 else out

    def steady_state_torque(self, angle: float | np.ndarray) -> float | np.ndarray:
        """[N m] torque needed to hold ``angle`` [rad] once every branch has relaxed (Fig. 3b).

        k_eq (q - q_r) + knee term; the Maxwell branches carry nothing at steady state.
        """
        d = np.asarray(angle, dtype=float) - self.rest_angle
        out = self.k_eq * d + np.asarray(self.knee_torque(angle))
        return float(out) if out.ndim == 0 else out

    def scaled(self, factor: float) -> MaxwellParams:
        """The same relaxation spectrum with every stiffness (and the knee) times ``factor``."""
        if not (math.isfinite(factor) and factor > 0):
            raise ValueError(f"stiffness scale factor = {factor!r} must be finite and > 0.")
        return dataclasses.replace(
            self,
            k_eq=self.k_eq * factor,
            k_branch=tuple(k * factor for k in self.k_branch),
            knee_stiffening=self.knee_stiffening * factor,
        )

    def relaxation_stiffness(self, t: float | np.ndarray) -> float | np.ndarray:
        """[N m/rad] G(t) = k_eq + sum k_i exp(-t / tau_i): step torque per radian at time t [s]."""
        t = np.asarray(t, dtype=float)
        k = np.asarray(self.k_branch)[:, None]
        tau = np.asarray(self.tau_branch)[:, None]
        out = self.k_eq + (k * np.exp(-np.atleast_1d(t)[None, :] / tau)).sum(axis=0)
        return float(out[0]) if t.ndim == 0 else out


#: The flexure as estimated from its geometry and material (the defaults above).
FROG_FLEXURE_NOMINAL = MaxwellParams()

# CALIBRATED on 004 §II-E / Fig. 4b: "deforming the flexures requires a maximum of 30% of the hard
# grasp tension", i.e. the no-contact 5 s closing peaks at 3.0 N of cable tension. The nominal
# flexure gives 0.46 N in the FROG model, so every stiffness is scaled by the factor below; the
# relaxation spectrum (time constants, relative weights) is unchanged. The scale lumps into the
# flexure whatever else resists a free closing on the real gripper (bellows, guide friction),
# which the model does not have. Reproduced by
# workbench.devices.frog.rigs.closing.calibrate_flexure_scale
# (tests/frog/test_frog_diagram.py checks it).
FROG_FLEXURE_STIFFNESS_SCALE = 6.6
FROG_FLEXURE_TARGET_PEAK_TENSION = 3.0  # [N] 30 % of the 10 N hard-grasp tension, 004 §II-E

# ASSUMPTION: 004 characterises one flexure design ("test flexures") and uses it at both joints;
# the distal flexure is modelled identical to the proximal one. Pass another MaxwellParams to
# study a stiffer distal joint.
FROG_PROXIMAL_FLEXURE = FROG_FLEXURE_NOMINAL.scaled(FROG_FLEXURE_STIFFNESS_SCALE)
FROG_DISTAL_FLEXURE = FROG_PROXIMAL_FLEXURE
