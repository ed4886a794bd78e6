"""Fabric finger actuator (FFA) of the sensorized soft hand (000): Table 1, geometry and bending.

Source: ``000_1b7499ad8f32de4d.txt``, §"Development of Sensorized Soft Robotic Hand" (FFA
fabrication, Table 1, :data:`TABLE_1` exactly as printed; row V's "150 folds" is a misprint, the
model uses N = actuation length / fold base = 4, 6, 6, 6, 5, :func:`segment_count`) and
§"Performance Evaluation" (bending angle, Fig. 8A). Each FFA is a chain of N rigid 25 mm fold
segments; a segment at angle theta and gauge pressure p feels the flexion kappa p, the
elasticity -k (theta - theta_0) and the backing layer's straightening -beta (p - p_s)_+ theta,
so (000 §Performance)

    Theta(p) = (Theta_0 + a p) / (1 + c (p - p_s)_+),   a = N kappa / k,   c = beta / k,

with Theta_0, a, c solved from the printed 0, 75 and 120 kPa angles (:meth:`FFAParams.calibration`,
Cramer's rule; p_s = 75 kPa from the text) and kappa = w_c h^2 / 2 sized from the fold's
circular arch (:func:`fold_height`, ASSUMPTION). Derivation, calibration and the absolute scale:
``urdf/ffa_hand/README.md``, "Bending model of one FFA". Imports nothing of the workbench but
:mod:`workbench.core.quantity` (bottom layer).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workbench.core.quantity import count, quantity, relation, validate

__all__ = [
    "FINGER_KEYS",
    "TABLE_1",
    "FFACalibration",
    "FFAParams",
    "FingerType",
    "finger_type",
    "fold_height",
    "segment_count",
]

_DEG = math.pi / 180.0
_KPA = 1e3  # [Pa]
_MM = 1e-3  # [m]


@dataclass(frozen=True)
class FingerType:
    """One row of 000 Table 1, exactly as printed (lengths converted to m).

    Attributes:
        key: Roman numeral of the digit ("I" .. "V").
        name: the printed Latin name.
        alias: the English digit name (thumb, index, middle, ring, little).
        folds_printed: the printed "Folds" entry (row V prints 150: a misprint, see
            README "Bending model of one FFA").
        actuation_length: [m] printed actuation length (sum of fold bases).
        actual_length: [m] printed mean actual finger length.
        actual_length_std: [m] printed spread of the actual finger length.
    """

    key: str
    name: str
    alias: str
    folds_printed: int
    actuation_length: float
    actual_length: float
    actual_length_std: float


#: 000 Table 1, "Dimensions of FFAs used in this study", exactly as printed.
TABLE_1: tuple[FingerType, ...] = (
    FingerType("I", "Pollex", "thumb", 4, 100 * _MM, 105 * _MM, 9.3 * _MM),
    FingerType("II", "Digitus secundus manus", "index", 6, 150 * _MM, 150 * _MM, 16.6 * _MM),
    FingerType("III", "Digitus medius manus", "middle", 6, 150 * _MM, 157 * _MM, 14.7 * _MM),
    FingerType("IV", "Digitus quartus manus", "ring", 6, 150 * _MM, 146 * _MM, 15 * _MM),
    # Folds printed "150": a misprint (125 mm / 25 mm = 5 folds); kept as printed.
    FingerType("V", "Digitus minimus manus", "little", 150, 125 * _MM, 124 * _MM, 12.7 * _MM),
)
FINGER_KEYS: tuple[str, ...] = tuple(f.key for f in TABLE_1)


def finger_type(key: str | FingerType) -> FingerType:
    """The Table 1 row of ``key``: a Roman numeral ("I" .. "V") or an English digit name
    ("thumb", "index", "middle", "ring", "little"), case-insensitive.

    Raises:
        ValueError: for an unknown key, listing the accepted ones.
    """
    if isinstance(key, FingerType):
        return key
    if isinstance(key, str):
        k = key.strip()
        for row in TABLE_1:
            if k.upper() == row.key or k.lower() == row.alias:
                return row
    accepted = ", ".join(f"{r.key!r}/{r.alias!r}" for r in TABLE_1)
    raise ValueError(f"unknown FFA finger type {key!r}; expected one of {accepted} (000 Table 1).")


def fold_height(fold_length: float, fold_base: float) -> float:
    """[m] height of a fold of bladder length ``fold_length`` on a base ``fold_base``, taken as a
    circular arch (ASSUMPTION): alpha / sin(alpha) = L_f / b, R = L_f / (2 alpha),
    h = R (1 - cos alpha). Requires fold_base < fold_length < pi / 2 * fold_base (an arch no
    more than a half circle)."""
    ratio = fold_length / fold_base
    if not 1.0 < ratio < math.pi / 2:
        raise ValueError(
            f"fold_length / fold_base = {ratio:g} must lie in (1, pi/2) for a circular-arch fold "
            f"(fold_length = {fold_length:g} m, fold_base = {fold_base:g} m)."
        )
    lo, hi = 1e-9, math.pi / 2  # alpha / sin(alpha) is increasing on (0, pi/2]
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid / math.sin(mid) < ratio:
            lo = mid
        else:
            hi = mid
    alpha = 0.5 * (lo + hi)
    radius = fold_length / (2.0 * alpha)
    return radius * (1.0 - math.cos(alpha))


@dataclass(frozen=True)
class FFACalibration:
    """The bending model's constants derived from :class:`FFAParams` (SI units).

    Attributes:
        rest_angle: [rad] theta_0, the per-segment rest angle (0 kPa curl / N_cal).
        flex_gain: [rad/Pa] a = N_cal kappa / k, the total bending per pressure below onset.
        stiffening_gain: [1/Pa] c = beta / k, the relative stiffening per pressure above onset.
        onset_pressure: [Pa] p_s.
        torque_per_pressure: [m^3] kappa per segment (ASSUMPTION, fold geometry).
        stiffness: [N m/rad] k per segment.
        stiffening: [N m/(rad Pa)] beta per segment.
    """

    rest_angle: float
    flex_gain: float
    stiffening_gain: float
    onset_pressure: float
    torque_per_pressure: float
    stiffness: float
    stiffening: float


@dataclass(frozen=True)
class FFAParams:
    """One fabric finger actuator (000): geometry, mass, and the calibrated bending model."""

    # --- geometry (000 §Development) -------------------------------------------------------------
    fold_length: float = quantity(
        38 * _MM,
        unit="m",
        low=0.0,
        high=0.2,
        low_open=True,
        source="000 §Development: 'The length of the folds ... were 38 ... mm'",
    )
    fold_base: float = quantity(
        25 * _MM,
        unit="m",
        low=0.0,
        high=0.2,
        low_open=True,
        source="000 §Development: 'the base of the folds were ... 25 mm'; actuation length = "
        "sum of fold bases; also the segment length of the chain model",
    )
    channel_width: float = quantity(
        22 * _MM,
        unit="m",
        low=0.0,
        high=0.1,
        low_open=True,
        source="000 §Development: 'a fully sealed bladder with a channel width of 22 mm'",
    )
    width: float = quantity(
        32 * _MM,
        unit="m",
        low=0.0,
        high=0.1,
        low_open=True,
        source="ASSUMPTION: 22 mm channel + 2 x 5 mm seals (000 §Development, 'A 5 mm width "
        "sealing area was reserved at the top and bottom of the air channel'); segment box width",
    )
    thickness: float = quantity(
        17 * _MM,
        unit="m",
        low=0.0,
        high=0.1,
        low_open=True,
        source="ASSUMPTION: fold arch height ~12 mm (fold_height) + ~5 mm extension bladder and "
        "backing; segment box thickness",
    )
    mass: float = quantity(
        16.8e-3,
        unit="kg",
        low=0.0,
        high=1.0,
        low_open=True,
        source="000 §Development: 'The average weight of a FFA was ~16.8 g'; ASSUMPTION: every "
        "finger type weighs the average (per-type masses not printed), spread evenly over the "
        "segments",
    )
    # --- bending angle data (000 §Performance, Fig. 8A) -------------------------------------------
    rest_bending_angle: float = quantity(
        112.33 * _DEG,
        unit="rad",
        low=0.0,
        high=math.pi,
        source="000 §Performance: 'During the depressurized state, FFA has a bending angle of "
        "112.33 +- 3.95 deg (baseline)'",
    )
    peak_pressure: float = quantity(
        75 * _KPA,
        unit="Pa",
        low=0.0,
        high=1e6,
        low_open=True,
        source="000 §Performance: 'The maximum bending angle ... is 166.39 deg at 75 kPa'",
    )
    peak_bending_angle: float = quantity(
        166.39 * _DEG,
        unit="rad",
        low=0.0,
        high=2 * math.pi,
        source="000 §Performance, Fig. 8A: 166.39 deg at 75 kPa (no spread printed)",
    )
    high_pressure: float = quantity(
        120 * _KPA,
        unit="Pa",
        low=0.0,
        high=1e6,
        low_open=True,
        source="000 §Performance: '... reduces to 157.76 +- 8.86 deg at 120 kPa'",
    )
    high_bending_angle: float = quantity(
        157.76 * _DEG,
        unit="rad",
        low=0.0,
        high=2 * math.pi,
        source="000 §Performance, Fig. 8A: 157.76 +- 8.86 deg at 120 kPa",
    )
    onset_pressure: float = quantity(
        75 * _KPA,
        unit="Pa",
        low=0.0,
        high=1e6,
        source="000 §Performance: 'when the pressure increases to a certain value (in this case, "
        "75 kPa), the restricted segments ... stiffen and begin to straighten the folded "
        "actuator into a beam'; p_s of the straightening torque (not fitted)",
    )
    calibration_segments: int = count(
        6,
        low=1,
        high=100,
        source="ASSUMPTION: the characterised FFA (000 Fig. 8A, type not stated) is the 6-fold, "
        "150 mm type of fingers II-IV (Table 1)",
    )
    max_pressure: float = quantity(
        120 * _KPA,
        unit="Pa",
        low=0.0,
        high=1e6,
        low_open=True,
        source="000 §Performance: the rig's range 0-120 kPa (also the hand's highest grasp "
        "pressure); the model is not used beyond the data",
    )
    # --- absolute scale and dynamics (ASSUMPTION) -------------------------------------------------
    relaxation_time: float = quantity(
        0.02,
        unit="s",
        low=0.0,
        high=10.0,
        low_open=True,
        source="ASSUMPTION: fabric/air viscous time b / k of a fold; joint damping b = k x 20 ms "
        "(000 prints no dynamics)",
    )
    friction: float = quantity(
        0.6,
        unit="",
        low=0.0,
        high=3.0,
        source="ASSUMPTION: TPU-coated fabric on dry objects",
    )
    pull_friction: float = quantity(
        1.004,
        unit="",
        low=0.0,
        high=3.0,
        source="CALIBRATED on the 000 §Performance / Fig. 8B point 6.05 N at 120 kPa by "
        "workbench.devices.ffa_hand.rigs.finger_pull.calibrate_friction (run: python -m "
        "workbench.devices.ffa_hand.rigs.finger_pull; "
        "1.0038 at the rig's 0.5 ms step): the fabric-on-test-cylinder Coulomb coefficient of "
        "the pull rig only (the 30/60/90 kPa forces are its predictions)",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _pressures_ordered(self) -> str | None:
        """The bending data's pressures are ordered: peak < high <= max."""
        if not self.peak_pressure < self.high_pressure <= self.max_pressure:
            return (
                f"need peak_pressure < high_pressure <= max_pressure, got "
                f"{self.peak_pressure:g} Pa, {self.high_pressure:g} Pa, {self.max_pressure:g} Pa."
            )
        return None

    @relation
    def _onset_before_peak(self) -> str | None:
        """The straightening starts at or before the maximum."""
        if not self.onset_pressure <= self.peak_pressure:
            return (
                f"onset_pressure = {self.onset_pressure:g} Pa must not exceed peak_pressure = "
                f"{self.peak_pressure:g} Pa (the straightening starts at or before the maximum)."
            )
        return None

    @relation
    def _fold_is_an_arch(self) -> str | None:
        """A fold is a circular arch of at most a half circle (:func:`fold_height`)."""
        try:
            fold_height(self.fold_length, self.fold_base)
        except ValueError as err:
            return str(err)
        return None

    @relation
    def _angle_rises_then_falls(self) -> str | None:
        """The bending data give positive gains: the angle rises to the peak, then falls."""
        try:
            cal = self.calibration()
        except ValueError as err:
            return str(err)
        if not (cal.flex_gain > 0 and cal.stiffening_gain > 0):
            return (
                f"the bending data give flex_gain = {cal.flex_gain:g} rad/Pa and "
                f"stiffening_gain = {cal.stiffening_gain:g} 1/Pa; both must be > 0 (the angle must "
                f"rise up to the peak and fall after it). Check the three bending-angle fields."
            )
        return None

    # --- derived ----------------------------------------------------------------------------------
    def calibration(self) -> FFACalibration:
        """Solve README "Bending model of one FFA"'s 2 x 2 system for a and c, then k and beta."""
        t0, t1, t2 = self.rest_bending_angle, self.peak_bending_angle, self.high_bending_angle
        p1, p2, ps = self.peak_pressure, self.high_pressure, self.onset_pressure
        d1, d2 = max(p1 - ps, 0.0), max(p2 - ps, 0.0)
        # [p1, -t1 d1; p2, -t2 d2] [a; c] = [t1 - t0; t2 - t0]
        det = -p1 * t2 * d2 + p2 * t1 * d1
        if det == 0.0:
            raise ValueError("the bending-angle calibration system is singular.")
        a = ((t1 - t0) * (-t2 * d2) - (-t1 * d1) * (t2 - t0)) / det
        c = (p1 * (t2 - t0) - p2 * (t1 - t0)) / det
        n = self.calibration_segments
        kappa = self.channel_width * fold_height(self.fold_length, self.fold_base) ** 2 / 2.0
        k = n * kappa / a if a > 0 else math.nan
        return FFACalibration(
            rest_angle=t0 / n,
            flex_gain=a,
            stiffening_gain=c,
            onset_pressure=ps,
            torque_per_pressure=kappa,
            stiffness=k,
            stiffening=c * k,
        )

    @property
    def damping(self) -> float:
        """[N m s/rad] joint damping b = k x relaxation_time."""
        return self.calibration().stiffness * self.relaxation_time


def segment_count(params: FFAParams, finger: str | FingerType) -> int:
    """N = actuation length / fold base of a Table 1 finger type (4, 6, 6, 6, 5 by default).

    Raises:
        ValueError: for an unknown finger type, or if the actuation length is not a whole number
            of fold bases.
    """
    row = finger_type(finger)
    ratio = row.actuation_length / params.fold_base
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-6:
        raise ValueError(
            f"finger type {row.key}: actuation length {row.actuation_length:g} m is not a whole "
            f"number of fold bases ({params.fold_base:g} m): ratio {ratio:g}."
        )
    return n
