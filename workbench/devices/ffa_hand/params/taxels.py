"""Piezoresistive fabric taxel arrays of the 000 fabric pneumatic hand (force sensor array, Fig. 4).

Source: ``000_1b7499ad8f32de4d.txt`` §"Development of Sensorized Soft Robotic Hand": four 7 x 7 mm
taxels per array, 4 mm apart, whose voltage drops with the load; five arrays, one per finger,
recorded at 100 Hz. Taxel i of an array covers |x - x_i| <= side / 2, |y| <= side / 2 of its pad
frame S (z_S the outward pad normal, x_S along the finger), x_i = (i - (n - 1) / 2) (side + gap).
Read-out law (ASSUMPTION; 000 gives the qualitative behaviour only):

    R(P) = R0 (1 + P / P0)^-n,   P = F / side^2,   V(P) = V_s R(P) / (R_ref + R(P)),

read by a 10-bit ADC on a 5 V reference (:func:`adc_counts_from_voltage`); the inverses are
:func:`pressure_from_voltage` and :func:`load_from_voltage`. The layout, the law's reasoning and
worked values: ``urdf/ffa_hand/README.md``, "Taxel arrays". Imports nothing of the workbench beyond
:mod:`workbench.core.quantity` (bottom layer).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from workbench.core.quantity import count, quantity, relation, validate

__all__ = [
    "TaxelArrayParams",
    "adc_counts_from_voltage",
    "load_from_voltage",
    "pressure_from_voltage",
    "voltage_from_load",
    "voltage_from_pressure",
]

ArrayLike = float | np.ndarray


def _arr(x: ArrayLike) -> np.ndarray:
    return np.asarray(x, dtype=float)


def _out(x: np.ndarray) -> ArrayLike:
    return float(x) if x.ndim == 0 else x


@dataclass(frozen=True)
class TaxelArrayParams:
    """One finger's piezoresistive taxel array and its read-out (SI units; module docstring).

    Attributes:
        num_taxels: taxels per array, in a line along x_S (000: four).
        side: [m] side of each square taxel (000: 7 mm).
        gap: [m] gap between the edges of adjacent taxels (000: 4 mm).
        surface_tolerance: [m] a contact point loads a taxel only if |z_S| <= this (rejects
            contacts on other faces of the pad body that project into a footprint).
        supply_voltage: [V] divider supply V_s.
        rest_resistance: [Ohm] fabric resistance R0 at zero load.
        reference_resistance: [Ohm] fixed divider resistor R_ref.
        pressure_scale: [Pa] P0 of R = R0 (1 + P/P0)^-n.
        exponent: n of that power law.
        noise_std: [V] std of the additive Gaussian noise on each sampled voltage.
        adc_reference: [V] ADC full scale.
        adc_bits: ADC resolution.
        sample_period: [s] sample period of the read-out (000: 100 Hz).
    """

    num_taxels: int = count(
        4, low=1, high=64, source="000 §Development of Sensorized Soft Robotic Hand: four taxels"
    )
    side: float = quantity(
        7e-3,  # 7 mm
        unit="m",
        low=0.0,
        high=0.1,
        low_open=True,
        source="000 §Development of Sensorized Soft Robotic Hand: 7 mm by 7 mm",
    )
    gap: float = quantity(
        4e-3,  # 4 mm
        unit="m",
        low=0.0,
        high=0.1,
        source="000 §Development of Sensorized Soft Robotic Hand: 4 mm between adjacent taxels",
    )
    # ASSUMPTION: 2 mm, about the sensor laminate plus a point contact's half-penetration; the
    # pad body's back or side faces are further than that from the pad surface.
    surface_tolerance: float = quantity(
        2e-3,
        unit="m",
        low=0.0,
        high=0.1,
        low_open=True,
        source="ASSUMPTION: laminate thickness + half penetration ~ 2 mm",
    )
    # ASSUMPTION: 000 names no circuit; 5 V is the usual microcontroller (Arduino-class) rail.
    supply_voltage: float = quantity(
        5.0,
        unit="V",
        low=0.0,
        high=50.0,
        low_open=True,
        source="ASSUMPTION: 5 V microcontroller rail (000 gives no circuit)",
    )
    # ASSUMPTION: piezoresistive fabrics (e.g. Eeontex/LTT-SLPA) sheet resistances of 10..100
    # kOhm/sq; 20 kOhm across a 7 x 7 mm taxel electrode pair.
    rest_resistance: float = quantity(
        20e3,
        unit="Ohm",
        low=0.0,
        high=1e9,
        low_open=True,
        source="ASSUMPTION: piezoresistive fabric ~ 20 kOhm unloaded",
    )
    # ASSUMPTION: R_ref = R0 puts the idle reading at V_s / 2, the divider's most sensitive
    # operating point at no load (dV/dR is largest at R = R_ref).
    reference_resistance: float = quantity(
        20e3,
        unit="Ohm",
        low=0.0,
        high=1e9,
        low_open=True,
        source="ASSUMPTION: R_ref = R0, idle at V_s / 2",
    )
    # ASSUMPTION: 10 kPa = 0.49 N on one 49 mm^2 taxel halves R: the 000 objects (20 daily items,
    # 50..120 kPa actuation) load a fingertip taxel with O(0.1..5) N, spanning the law's knee.
    pressure_scale: float = quantity(
        10e3,
        unit="Pa",
        low=0.0,
        high=1e8,
        low_open=True,
        source="ASSUMPTION: 10 kPa (0.49 N per taxel) halves R; knee within 0.1..5 N",
    )
    # ASSUMPTION: n = 1, conductance linear in pressure (first-order fabric model).
    exponent: float = quantity(
        1.0,
        unit="",
        low=0.0,
        high=10.0,
        low_open=True,
        source="ASSUMPTION: conductance linear in pressure (n = 1)",
    )
    # ASSUMPTION: 5 mV ~ 1 LSB: divider + unshielded fabric leads pick up a few mV.
    noise_std: float = quantity(
        5e-3,
        unit="V",
        low=0.0,
        high=5.0,
        source="ASSUMPTION: ~1 LSB (5 mV) of electrical noise",
    )
    adc_reference: float = quantity(
        5.0,
        unit="V",
        low=0.0,
        high=50.0,
        low_open=True,
        source="ASSUMPTION: ADC referenced to the 5 V supply (ratiometric divider)",
    )
    adc_bits: int = count(10, low=1, high=24, source="ASSUMPTION: 10-bit microcontroller ADC")
    sample_period: float = quantity(
        0.01,
        unit="s",
        low=1e-4,
        high=10.0,
        source="000 §Grip State Estimation Networks and Experiments: recorded at 100 Hz",
    )

    def __post_init__(self) -> None:
        validate(self)

    @relation
    def _supply_within_adc(self) -> str | None:
        """The divider's supply does not exceed the ADC's reference."""
        if self.supply_voltage > self.adc_reference:
            return (
                f"supply_voltage = {self.supply_voltage!r} V exceeds adc_reference = "
                f"{self.adc_reference!r} V: the idle reading {self.idle_voltage:.4g} V could rail "
                "the ADC; lower the supply or raise the reference."
            )
        return None

    @property
    def pitch(self) -> float:
        """[m] centre-to-centre distance of adjacent taxels, side + gap (11 mm)."""
        return self.side + self.gap

    @property
    def area(self) -> float:
        """[m^2] one taxel's footprint side^2 (49 mm^2)."""
        return self.side * self.side

    @property
    def centres(self) -> np.ndarray:
        """(n) [m] taxel centres x_i = (i - (n - 1) / 2) pitch along x_S (y_S = 0)."""
        i = np.arange(self.num_taxels, dtype=float)
        return (i - 0.5 * (self.num_taxels - 1)) * self.pitch

    @property
    def idle_voltage(self) -> float:
        """[V] reading at zero load, V_s R0 / (R_ref + R0) (2.5 V)."""
        r0 = self.rest_resistance
        return self.supply_voltage * r0 / (self.reference_resistance + r0)

    @property
    def lsb(self) -> float:
        """[V] ADC step adc_reference / 2^bits (4.883 mV)."""
        return self.adc_reference / 2**self.adc_bits


def voltage_from_pressure(pressure: ArrayLike, params: TaxelArrayParams | None = None) -> ArrayLike:
    """[V] divider reading for taxel pressure ``pressure`` [Pa] >= 0 (module docstring law).

    Raises:
        ValueError: a pressure that is negative or not finite.
    """
    p = TaxelArrayParams() if params is None else params
    x = _arr(pressure)
    if np.any(~np.isfinite(x) | (x < 0.0)):
        raise ValueError(
            f"pressure = {pressure!r} Pa must be finite and >= 0 (a taxel reads compression only)."
        )
    r = p.rest_resistance * (1.0 + x / p.pressure_scale) ** (-p.exponent)
    return _out(p.supply_voltage * r / (p.reference_resistance + r))


def voltage_from_load(load: ArrayLike, params: TaxelArrayParams | None = None) -> ArrayLike:
    """[V] reading for a normal load ``load`` [N] >= 0 spread over one taxel (P = F / side^2)."""
    p = TaxelArrayParams() if params is None else params
    f = _arr(load)
    if np.any(~np.isfinite(f) | (f < 0.0)):
        raise ValueError(
            f"load = {load!r} N must be finite and >= 0 (a taxel reads compression only)."
        )
    return voltage_from_pressure(f / p.area, p)


def pressure_from_voltage(voltage: ArrayLike, params: TaxelArrayParams | None = None) -> ArrayLike:
    """[Pa] the pressure that gives reading ``voltage`` [V], inverse of
    :func:`voltage_from_pressure`. Readings at or above the idle voltage (noise) return 0 Pa.

    Raises:
        ValueError: a voltage that is not finite or outside (0, supply_voltage] V (0 V would be
            infinite pressure: the law saturates, so low readings carry little information).
    """
    p = TaxelArrayParams() if params is None else params
    v = _arr(voltage)
    if np.any(~np.isfinite(v) | (v <= 0.0) | (v > p.supply_voltage)):
        raise ValueError(
            f"voltage = {voltage!r} V must be in (0, {p.supply_voltage:g}] V; 0 V is the "
            f"saturated (infinite-load) limit of the divider and cannot be inverted."
        )
    v = np.minimum(v, p.idle_voltage)
    r = p.reference_resistance * v / (p.supply_voltage - v)
    return _out(p.pressure_scale * ((p.rest_resistance / r) ** (1.0 / p.exponent) - 1.0))


def load_from_voltage(voltage: ArrayLike, params: TaxelArrayParams | None = None) -> ArrayLike:
    """[N] the taxel load for reading ``voltage`` [V] (:func:`pressure_from_voltage` x area)."""
    p = TaxelArrayParams() if params is None else params
    return _out(_arr(pressure_from_voltage(voltage, p)) * p.area)


def adc_counts_from_voltage(
    voltage: ArrayLike, params: TaxelArrayParams | None = None
) -> ArrayLike:
    """ADC counts clip(floor(V 2^bits / V_ref), 0, 2^bits - 1); non-finite raises."""
    p = TaxelArrayParams() if params is None else params
    v = _arr(voltage)
    if not np.all(np.isfinite(v)):
        raise ValueError(f"voltage = {voltage!r} V must be finite.")
    return _out(np.clip(np.floor(v / p.lsb), 0, 2**p.adc_bits - 1))
