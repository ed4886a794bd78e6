"""Piezoresistive fabric taxel arrays of the 000 fabric pneumatic hand (force sensor array, Fig. 4).

Source: ``000_1b7499ad8f32de4d.txt`` §"Development of Sensorized Soft Robotic Hand": "Each array
of piezoresistive sensor consisted of four taxels, each of which measured to be 7 mm by 7 mm.
Spatial resolution between adjacent taxel was 4 mm. Due to changes in resistance upon application
of force, voltage output of the sensor changed from its idle state. The extent of voltage drop
depended on the applied load on the sensor." Five arrays, one per finger. §"Grip State
Estimation Networks and Experiments": IMU and force sensor readings "recorded at 100 Hz".

Layout (frame convention, decided here). Each finger's array lives in a pad frame S fixed to the
finger's pad body B (pose X_BS given by the caller): z_S is the outward pad normal (pointing from
the finger towards the object), x_S runs along the finger's long axis (base -> tip), y_S = z_S x
x_S across the finger; the origin So is the centre of the array on the pad surface. Taxel i
(i = 0..n-1) covers the square

    |x - x_i| <= side / 2,  |y| <= side / 2,   x_i = (i - (n - 1) / 2) (side + gap)

(n = 4: x_i = (i - 1.5) 11 mm = -16.5, -5.5, 5.5, 16.5 mm; the array spans 4 side + 3 gap = 40 mm).
The offset of the array along the finger is the translation of X_BS. The 4 mm "spatial
resolution" is read as the gap between the edges of adjacent taxels (pitch = 11 mm); points in the
gaps or outside the squares load no taxel.

Read-out law (ASSUMPTION; 000 gives the qualitative behaviour only, no circuit or calibration).
The piezoresistive fabric between the printed electrodes is modelled with a conductance that
grows linearly with the pressure on the taxel (contact-area growth between fibres, the usual
first-order model of conductive fabric, generalised to an exponent n):

    R(P) = R0 (1 + P / P0)^-n,          P = F / side^2 (load F [N] spread over the taxel)

read by a voltage divider: the fabric is the low-side resistor under a fixed R_ref to the supply
V_s, and the ADC reads the fabric's voltage

    V(P) = V_s R(P) / (R_ref + R(P)),   V_idle = V(0) = V_s R0 / (R_ref + R0).

V falls monotonically from V_idle (no load, "idle state") towards 0 V as P grows: the "voltage
drop ... depended on the applied load" of 000, saturating (dV/dP -> 0) because R -> 0. With
R_ref = R0 the idle reading is V_s / 2 (the divider's most sensitive point at no load). Inverse:

    R = R_ref V / (V_s - V),   P = P0 ((R0 / R)^(1/n) - 1),   F = P side^2.

Worked values (defaults V_s = 5 V, R0 = R_ref = 20 kOhm, P0 = 10 kPa, n = 1, side = 7 mm):
area 49 mm^2, V_idle = 2.5 V; F = 0.49 N (P = P0) -> R = 10 kOhm, V = 5/3 = 1.6667 V;
F = 4.9 N (P = 100 kPa) -> R = 20/11 kOhm, V = 5/12 = 0.41667 V (83 % of the full drop).
The ADC (10 bit, 5 V reference, LSB 4.883 mV) reads counts = clip(floor(V / LSB), 0, 2^bits - 1)
and the host receives counts * LSB.

This module imports nothing of the workbench beyond :mod:`workbench.core.quantity` (bottom layer).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from workbench.core.quantity import count, quantity, validate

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
        if self.supply_voltage > self.adc_reference:
            raise ValueError(
                f"TaxelArrayParams.supply_voltage = {self.supply_voltage!r} V exceeds "
                f"adc_reference = {self.adc_reference!r} V: the idle reading "
                f"{self.idle_voltage:.4g} V could rail the ADC; lower the supply or raise the "
                f"reference."
            )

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
