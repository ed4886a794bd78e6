"""SoftDelta: Cartesian stiffness per configuration, the 81-point map, 3 s simulations.

Simulations: a 3 s hold of the grasp pose (soft and rigid), and "softdelta-tracking-3s", one
3 s trajectory-tracking trial of the soft SoftDelta with the JointTrackingController (IK
feedforward + PID, 001 §III-C / §V) on the min-jerk cycle; the same per-step cost as one ILC
iteration. Target for all three: real-time factor >= 2 (1.5 s wall).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from workbench.core.bench import Case

GRASP_Q = -0.2443  # [rad] 001 §IV-B grasp configuration
CALLS = 200
SIM_TIME = 3.0  # [s]


def _stiffness_setup() -> Any:
    from workbench.devices.softdelta.stiffness import loaded_joint_torque

    q = np.full(3, GRASP_Q)
    return q, np.full(3, 10.0), loaded_joint_torque(q)


def _stiffness_calls(state: Any) -> None:
    from workbench.devices.softdelta.stiffness import cartesian_stiffness

    q, sigma, tau = state
    for _ in range(CALLS):
        cartesian_stiffness(q, sigma, tau)


def _map(_: Any) -> None:
    from workbench.devices.softdelta.stiffness import stiffness_map

    stiffness_map()


def _hold_setup(robot: str) -> Any:
    from workbench.devices.softdelta.diagram import SoftDeltaConfig, build_softdelta_diagram

    preset = 0.9 if robot == "soft" else 0.0
    return build_softdelta_diagram(SoftDeltaConfig(robot=robot, preset=preset))


def _hold(delta: Any) -> None:
    from pydrake.systems.analysis import Simulator

    simulator = Simulator(delta.diagram)
    context = simulator.get_mutable_context()
    delta.set_initial_state(context, GRASP_Q)
    name = "equilibrium_preset" if delta.config.robot == "soft" else "desired_state"
    delta.diagram.GetInputPort(f"softdelta.{name}").FixValue(context, delta.command(GRASP_Q))
    delta.diagram.GetInputPort("softdelta.platform_force").FixValue(context, np.zeros(3))
    simulator.Initialize()
    simulator.AdvanceTo(SIM_TIME)


def _tracking(_: Any) -> None:
    from workbench.devices.softdelta.rigs.tracking import run_pid

    run_pid()  # builds the diagram + controller, simulates the 3 s cycle, resamples the logs


def cases(quick: bool) -> list[Case]:
    """K_C per call (target 50 us), the 9 x 9 map (target 20 ms), 3 s holds and tracking (RTF 2)."""
    repeats = 3 if quick else 10
    return [
        Case(
            "softdelta-cartesian-stiffness",
            "K_C at the grasp pose (001 eq. 4), one call",
            _stiffness_calls,
            repeats=repeats,
            scale=1.0 / CALLS,
            target=50e-6,
            setup=_stiffness_setup,
        ),
        Case(
            "softdelta-stiffness-map-81",
            "K_C over the 9 x 9 grid at the grasp pose",
            _map,
            repeats=repeats,
            target=0.020,
        ),
        Case(
            "softdelta-hold-3s-soft",
            "3 s hold of the grasp pose, soft robot (stiff preset)",
            _hold,
            repeats=1 if quick else 3,
            target=SIM_TIME / 2,
            setup=lambda: _hold_setup("soft"),
            warmup=False,
        ),
        Case(
            "softdelta-hold-3s-rigid",
            "3 s hold of the grasp pose, rigid robot (PD)",
            _hold,
            repeats=1 if quick else 3,
            target=SIM_TIME / 2,
            setup=lambda: _hold_setup("rigid"),
            warmup=False,
        ),
        Case(
            "softdelta-tracking-3s",
            "3 s min-jerk tracking trial, soft robot + JointTrackingController (IK + PID)",
            _tracking,
            repeats=1 if quick else 3,
            target=SIM_TIME / 2,
        ),
    ]
