"""n soft pneumatic joint chambers, each filled and vented by a pair of on/off valves (002 Fig. 4).

Per channel, with absolute chamber pressure p, supply p_s, atmosphere p_a and valve openings
s_in, s_ex in [0, 1] (ramped over the valve's opening/closing time)::

    V = V0 + kappa theta,   mdot = s_in q(p_s -> p) - s_ex q(p -> p_a)   (ISO 6358 q, signed)
    dp/dt = n R T / V mdot - n p / V dV/dt,   tau = kappa (p - p_a)       (virtual work)

A periodic update of period h integrates in ``substeps``: the volume change by the exact
polytropic power law, the flow by backward Euler solved with safeguarded Newton (monotone
residual: never overshoots the supply or the atmosphere, unconditionally stable). With both
valves shut p V^n is conserved exactly. Outputs come from the state (no feedthrough). The
derivation and the stability argument are in ``workbench/physics/README.md`` ("Pneumatic
chambers").
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import (
    BasicVector,
    Context,
    DiscreteValues,
    InputPort,
    LeafSystem,
    OutputPort,
)

from workbench.physics.pneumatics import (
    ISO8778_DENSITY,
    ISO8778_TEMPERATURE,
    PneumaticSupply,
    SolenoidValve,
    flow_function_and_slope,
)

__all__ = ["PneumaticChambers"]

#: [Pa] a chamber this close to the pressure behind its open valve is settled (no flow step).
_SETTLED = 1e-3


class _Orifice:
    """Signed ISO 6358 flow A -> B of a fully open valve and its partial derivatives."""

    def __init__(self, valve: SolenoidValve, temperature: float) -> None:
        self._k = (
            valve.sonic_conductance * ISO8778_DENSITY * math.sqrt(ISO8778_TEMPERATURE / temperature)
        )
        self._b = valve.critical_pressure_ratio
        self._m = valve.subsonic_index

    def __call__(self, pa: np.ndarray, pb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, dq/dpa, dq/dpb) [kg/s, kg/(s Pa)]; q > 0 from A to B."""
        forward = pa >= pb
        hi = np.where(forward, pa, pb)
        lo = np.where(forward, pb, pa)
        r = lo / hi
        phi, dphi = flow_function_and_slope(r, self._b, self._m)
        f = self._k * hi * phi
        df_dhi = self._k * (phi - r * dphi)  # >= 0
        df_dlo = self._k * dphi  # <= 0
        q = np.where(forward, f, -f)
        dq_dpa = np.where(forward, df_dhi, -df_dlo)
        dq_dpb = np.where(forward, df_dlo, -df_dhi)
        return q, dq_dpa, dq_dpb


class PneumaticChambers(LeafSystem):
    """n polytropic soft-joint chambers behind inlet/exhaust on/off valves (discrete, ISO 6358).

    .. pydrake_system::
        name: PneumaticChambers
        input_ports:
        - valve_command
        - joint_angle
        - joint_velocity
        - supply_pressure (optional)
        output_ports:
        - chamber_pressure
        - joint_torque
        - mass_flow
        - valve_opening

    Inputs: ``valve_command`` (2n): inlet flags of channels 0..n-1, then exhaust flags of
    channels 0..n-1 (the row-major flattening of an (2, n) array [inlet; exhaust]); a value
    > 0.5 commands the valve open. ``joint_angle`` (n) [rad] theta; ``joint_velocity`` (n)
    [rad/s] theta_dot.

    Outputs (held between updates): ``chamber_pressure`` (n) [Pa] gauge p - p_a;
    ``joint_torque`` (n) [N m] kappa (p - p_a); ``mass_flow`` (n) [kg/s] net mass flow into each
    chamber averaged over the last step (in through the inlet minus out through the exhaust);
    ``valve_opening`` (2n) opening fractions in [0, 1], same layout as ``valve_command``.

    Args:
        dead_volume: V0 (n) [m^3] > 0, chamber + tubing volume at theta = 0.
        volume_per_radian: kappa (n) [m^3] >= 0, dV/dtheta = torque per gauge pressure.
        supply: PneumaticSupply (supply and atmospheric pressure, gas model).
        inlet_valve: SolenoidValve between the supply and each chamber.
        exhaust_valve: SolenoidValve between each chamber and the atmosphere (default: the
            inlet valve's values).
        time_step: [s] update period h > 0 (default 1 ms).
        substeps: number of sub-steps per update >= 1.
        initial_pressure: (n) or scalar [Pa] gauge chamber pressure of the default context.
        supply_pressure_input: declare the ``supply_pressure`` input (1) [Pa gauge, >= 0]: a
            regulator whose set point is an input (sampled at each update) replaces
            ``supply.supply_pressure``; the rest of ``supply`` (atmosphere, gas) still holds.
    """

    def __init__(
        self,
        dead_volume: ArrayLike,
        volume_per_radian: ArrayLike,
        supply: PneumaticSupply | None = None,
        inlet_valve: SolenoidValve | None = None,
        exhaust_valve: SolenoidValve | None = None,
        time_step: float = 1e-3,
        substeps: int = 4,
        initial_pressure: ArrayLike = 0.0,
        supply_pressure_input: bool = False,
    ) -> None:
        super().__init__()
        v0 = np.atleast_1d(np.asarray(dead_volume, dtype=float))
        kappa = np.atleast_1d(np.asarray(volume_per_radian, dtype=float))
        if v0.ndim != 1 or v0.size < 1 or not np.all(np.isfinite(v0)) or np.any(v0 <= 0.0):
            raise ValueError(f"dead_volume = {dead_volume!r} m^3 must be n finite values > 0.")
        if kappa.shape != v0.shape or not np.all(np.isfinite(kappa)) or np.any(kappa < 0.0):
            raise ValueError(
                f"volume_per_radian = {volume_per_radian!r} m^3 must be {v0.size} finite "
                f"values >= 0 (one per dead_volume)."
            )
        supply = PneumaticSupply() if supply is None else supply
        inlet_valve = SolenoidValve() if inlet_valve is None else inlet_valve
        exhaust_valve = inlet_valve if exhaust_valve is None else exhaust_valve
        if not isinstance(supply, PneumaticSupply):
            raise ValueError(f"supply = {supply!r} must be a PneumaticSupply.")
        for name, v in (("inlet_valve", inlet_valve), ("exhaust_valve", exhaust_valve)):
            if not isinstance(v, SolenoidValve):
                raise ValueError(f"{name} = {v!r} must be a SolenoidValve.")
        h = float(time_step) if isinstance(time_step, (int, float)) else float("nan")
        if not (math.isfinite(h) and h > 0.0):
            raise ValueError(f"time_step = {time_step!r} s must be finite and in (0, inf) s.")
        if not isinstance(substeps, int) or isinstance(substeps, bool) or substeps < 1:
            raise ValueError(f"substeps = {substeps!r} must be an integer >= 1.")
        n = v0.size
        p_init = np.broadcast_to(np.asarray(initial_pressure, dtype=float), (n,)).copy()
        p_init_abs = p_init + supply.atmospheric_pressure
        if not np.all(np.isfinite(p_init)) or np.any(p_init_abs <= 0.0):
            raise ValueError(
                f"initial_pressure = {initial_pressure!r} Pa (gauge) must be finite and above "
                f"-{supply.atmospheric_pressure:g} Pa (absolute pressure > 0)."
            )
        self._n = n
        self._v0, self._kappa = v0, kappa
        self._supply = supply
        self._inlet, self._exhaust = inlet_valve, exhaust_valve
        self._h, self._substeps = h, substeps
        self._q_in = _Orifice(inlet_valve, supply.temperature)
        self._q_ex = _Orifice(exhaust_valve, supply.temperature)
        self._same_valves = inlet_valve == exhaust_valve
        # opening-fraction change per sub-step of the valves' linear ramps (inf: instantaneous)
        hs = h / substeps
        t_open = np.concatenate(
            [np.full(n, inlet_valve.opening_time), np.full(n, exhaust_valve.opening_time)]
        )
        t_close = np.concatenate(
            [np.full(n, inlet_valve.closing_time), np.full(n, exhaust_valve.closing_time)]
        )
        self._rate_open = np.where(t_open > 0.0, hs / np.where(t_open > 0.0, t_open, 1.0), np.inf)
        self._rate_close = np.where(
            t_close > 0.0, hs / np.where(t_close > 0.0, t_close, 1.0), np.inf
        )

        self._command_port = self.DeclareVectorInputPort("valve_command", 2 * n)
        self._supply_port = (
            self.DeclareVectorInputPort("supply_pressure", 1) if supply_pressure_input else None
        )
        self._angle_port = self.DeclareVectorInputPort("joint_angle", n)
        self._velocity_port = self.DeclareVectorInputPort("joint_velocity", n)
        self._p_index = self.DeclareDiscreteState(p_init_abs)
        self._open_index = self.DeclareDiscreteState(np.zeros(2 * n))
        self._volume_index = self.DeclareDiscreteState(v0.copy())  # predicted end volume
        self._flow_index = self.DeclareDiscreteState(np.zeros(n))
        self._started_index = self.DeclareDiscreteState(np.zeros(1))
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=h, offset_sec=0.0, update=self._update)
        self._pressure_port = self.DeclareVectorOutputPort(
            "chamber_pressure", n, self._calc_pressure, prerequisites_of_calc={self.xd_ticket()}
        )
        self._torque_port = self.DeclareVectorOutputPort(
            "joint_torque", n, self._calc_torque, prerequisites_of_calc={self.xd_ticket()}
        )
        self._flow_port = self.DeclareStateOutputPort("mass_flow", self._flow_index)
        self._opening_port = self.DeclareStateOutputPort("valve_opening", self._open_index)

    # --- properties
    @property
    def num_channels(self) -> int:
        return self._n

    @property
    def dead_volume(self) -> np.ndarray:
        """(n) [m^3] V0."""
        return self._v0.copy()

    @property
    def volume_per_radian(self) -> np.ndarray:
        """(n) [m^3] kappa (also the torque per gauge pressure)."""
        return self._kappa.copy()

    @property
    def supply(self) -> PneumaticSupply:
        return self._supply

    @property
    def inlet_valve(self) -> SolenoidValve:
        return self._inlet

    @property
    def exhaust_valve(self) -> SolenoidValve:
        return self._exhaust

    @property
    def time_step(self) -> float:
        """[s] update period h."""
        return self._h

    @property
    def substeps(self) -> int:
        return self._substeps

    # --- ports
    def get_valve_command_input_port(self) -> InputPort:
        return self._command_port

    def get_supply_pressure_input_port(self) -> InputPort:
        """The regulator set point [Pa gauge]; only with ``supply_pressure_input=True``."""
        if self._supply_port is None:
            raise RuntimeError(
                "this PneumaticChambers has a fixed supply: build it with "
                "supply_pressure_input=True for a supply_pressure input."
            )
        return self._supply_port

    def get_joint_angle_input_port(self) -> InputPort:
        return self._angle_port

    def get_joint_velocity_input_port(self) -> InputPort:
        return self._velocity_port

    def get_chamber_pressure_output_port(self) -> OutputPort:
        return self._pressure_port

    def get_joint_torque_output_port(self) -> OutputPort:
        return self._torque_port

    def get_mass_flow_output_port(self) -> OutputPort:
        return self._flow_port

    def get_valve_opening_output_port(self) -> OutputPort:
        return self._opening_port

    # --- state helpers
    def volume(self, theta: ArrayLike) -> np.ndarray:
        """(n) [m^3] V0 + kappa theta."""
        return self._v0 + self._kappa * np.asarray(theta, dtype=float)

    def absolute_pressure(self, context: Context) -> np.ndarray:
        """(n) [Pa] absolute chamber pressure (the state)."""
        return context.get_discrete_state(self._p_index).value().copy()

    def set_pressure(self, context: Context, gauge_pressure: ArrayLike) -> None:
        """Set the chamber pressure state [Pa gauge] of ``context``."""
        p = np.broadcast_to(np.asarray(gauge_pressure, dtype=float), (self._n,))
        p_abs = p + self._supply.atmospheric_pressure
        if not np.all(np.isfinite(p_abs)) or np.any(p_abs <= 0.0):
            raise ValueError(f"gauge_pressure = {gauge_pressure!r} Pa gives p_abs <= 0.")
        context.SetDiscreteState(self._p_index, p_abs)

    def net_mass_flow(self, p_abs: ArrayLike, opening: ArrayLike) -> np.ndarray:
        """(n) [kg/s] net inflow s_in q(p_s -> p) - s_ex q(p -> p_a) at chamber pressure
        ``p_abs`` (n) [Pa absolute] and opening fractions ``opening`` (2n), at the fixed
        supply."""
        p = np.asarray(p_abs, dtype=float)
        s = np.asarray(opening, dtype=float)
        return self._flow(p, s[: self._n], s[self._n :], self._supply.supply_absolute)[0]

    # --- internals
    def _flow(
        self, p: np.ndarray, s_in: np.ndarray, s_ex: np.ndarray, p_supply: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(net mass flow, its slope in p) with the supply at ``p_supply`` [Pa absolute]."""
        sup = self._supply
        inlet = s_in > 0.0
        if self._same_valves and not np.any(inlet & (s_ex > 0.0)):
            # one valve (or none) open per channel: one orifice evaluation, upstream ->
            # downstream = supply -> chamber (inlet) or chamber -> atmosphere (exhaust)
            up = np.where(inlet, p_supply, p)
            down = np.where(inlet, p, sup.atmospheric_pressure)
            q, dq_up, dq_down = self._q_in(up, down)
            return (
                np.where(inlet, s_in * q, -s_ex * q),
                np.where(inlet, s_in * dq_down, -s_ex * dq_up),
            )
        ps = np.full_like(p, p_supply)
        pa = np.full_like(p, sup.atmospheric_pressure)
        q_in, _, dq_in = self._q_in(ps, p)
        q_ex, dq_ex, _ = self._q_ex(p, pa)
        return s_in * q_in - s_ex * q_ex, s_in * dq_in - s_ex * dq_ex

    def _implicit_flow_step(
        self, p: np.ndarray, s_in: np.ndarray, s_ex: np.ndarray, a: np.ndarray, p_supply: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Solve x = p + a mdot(x) per channel (a = h_s n R T / V); returns (x, mdot(x))."""
        sup = self._supply
        lo = np.minimum(np.minimum(p, sup.atmospheric_pressure), p_supply)
        hi = np.maximum(np.maximum(p, sup.atmospheric_pressure), p_supply)
        m0, dm0 = self._flow(p, s_in, s_ex, p_supply)
        x = np.clip(p + a * m0 / (1.0 - a * dm0), lo, hi)  # one Newton step from p
        for _ in range(60):
            m, dm = self._flow(x, s_in, s_ex, p_supply)
            g = x - p - a * m
            if np.max(np.abs(g)) < 1e-2:  # [Pa]: 1e-7 of the absolute pressure
                return x, m
            lo = np.where(g < 0.0, x, lo)
            hi = np.where(g > 0.0, x, hi)
            x_new = x - g / (1.0 - a * dm)  # g' = 1 - a dmdot/dp >= 1
            bad = ~np.isfinite(x_new) | (x_new < lo) | (x_new > hi)
            x = np.where(bad, 0.5 * (lo + hi), x_new)
        return x, self._flow(x, s_in, s_ex, p_supply)[0]

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        n = self._n
        sup = self._supply
        n_poly = sup.polytropic_index
        p_supply = sup.supply_absolute
        if self._supply_port is not None:
            value = float(self._supply_port.Eval(context)[0])
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"supply_pressure = {value!r} Pa (gauge) must be finite and >= 0.")
            p_supply = value + sup.atmospheric_pressure
        cmd = np.array(self._command_port.Eval(context), dtype=float)
        theta = np.array(self._angle_port.Eval(context), dtype=float)
        theta_dot = np.array(self._velocity_port.Eval(context), dtype=float)
        if not (np.all(np.isfinite(cmd)) and np.all(np.isfinite(theta))):
            raise ValueError(
                f"valve_command = {cmd!r} and joint_angle = {theta!r} rad must be finite."
            )
        if not np.all(np.isfinite(theta_dot)):
            raise ValueError(f"joint_velocity = {theta_dot!r} rad/s must be finite.")
        h, k = self._h, self._substeps
        hs = h / k
        v_k = self.volume(theta)
        v_end = self.volume(theta + h * theta_dot)
        if np.any(v_k <= 0.0) or np.any(v_end <= 0.0):
            raise ValueError(
                f"joint_angle = {theta!r} rad (velocity {theta_dot!r} rad/s) gives a chamber "
                f"volume V0 + kappa theta <= 0 (V0 = {self._v0!r} m^3, kappa = "
                f"{self._kappa!r} m^3); keep theta > -V0 / kappa."
            )
        p = context.get_discrete_state(self._p_index).value().copy()
        s = context.get_discrete_state(self._open_index).value().copy()
        started = context.get_discrete_state(self._started_index).value()[0] > 0.5
        if started:  # the sampled angle replaces the volume predicted at the last update
            v_pred = context.get_discrete_state(self._volume_index).value()
            p = p * (v_pred / v_k) ** n_poly
        want = cmd > 0.5
        rate_open, rate_close = self._rate_open, self._rate_close
        # valves that jump (no ramp) in the direction they are commanded
        instant = np.where(want, np.isinf(rate_open), np.isinf(rate_close))
        dv = self._kappa * theta_dot * hs
        mass = np.zeros(n)
        for j in range(k):
            v_a = v_k + j * dv
            v_b = v_a + dv
            p = p * (v_a / v_b) ** n_poly
            s_new = np.clip(np.where(want, s + rate_open, s - rate_close), 0.0, 1.0)
            # mean opening over the sub-step: exact on a ramp; an instantaneous valve
            # (infinite rate) is at its new opening for the whole sub-step
            s_mid = np.where(instant, s_new, 0.5 * (s + s_new))
            s = s_new
            s_in, s_ex = s_mid[:n], s_mid[n:]
            # channels where an open valve has a pressure difference across it, either way
            # (an exhausted chamber at atmosphere with its exhaust open has nothing to do)
            active = np.flatnonzero(
                ((s_in > 0.0) & (np.abs(p - p_supply) > _SETTLED))
                | ((s_ex > 0.0) & (np.abs(p - sup.atmospheric_pressure) > _SETTLED))
            )
            if active.size:
                a = hs * sup.pressure_gain / v_b[active]
                p_act, m = self._implicit_flow_step(
                    p[active], s_in[active], s_ex[active], a, p_supply
                )
                p[active] = p_act
                mass[active] += hs * m
        discrete_state.get_mutable_vector(self._p_index).SetFromVector(p)
        discrete_state.get_mutable_vector(self._open_index).SetFromVector(s)
        discrete_state.get_mutable_vector(self._volume_index).SetFromVector(v_end)
        discrete_state.get_mutable_vector(self._flow_index).SetFromVector(mass / h)
        discrete_state.get_mutable_vector(self._started_index).SetFromVector([1.0])

    def _calc_pressure(self, context: Context, output: BasicVector) -> None:
        p = context.get_discrete_state(self._p_index).value()
        output.SetFromVector(p - self._supply.atmospheric_pressure)

    def _calc_torque(self, context: Context, output: BasicVector) -> None:
        p = context.get_discrete_state(self._p_index).value()
        output.SetFromVector(self._kappa * (p - self._supply.atmospheric_pressure))
