"""Haptic hand (003 §III-B, §IV): force tracking with the motor network, and the network's training.

"haptic-force-tracking-5s": one 5 s force-tracking run (003 Fig. 8: network feedforward + eq. 7
PID, three fingers on the bottle, 3.6 N); the network is trained once in the untimed setup.
Target: real-time factor >= 1 (5 s wall). "haptic-motor-network-training": fit_motor_model
(003 §III-B, at most 1000 epochs with validation stopping) on the default lever calibration's
samples, recorded in the untimed setup. Target 60 s.
"""

from __future__ import annotations

from typing import Any

from workbench.core.bench import Case

SIM_TIME = 5.0  # [s] simulated
TRACKING_TARGET = 5.0  # [s] wall: real-time factor >= 1
TRAINING_TARGET = 60.0  # [s] wall
REFERENCE = 3.6  # [N] 003 §IV


def _calibration() -> Any:
    from workbench.devices.haptic_hand.rigs.calibration import lever_calibration

    return lever_calibration()


def _train(data: Any) -> Any:
    from workbench.devices.haptic_hand.motor_model import fit_motor_model

    return fit_motor_model(data.torque_measured, data.current)


def _tracking_setup() -> Any:
    return _train(_calibration())


def _tracking(model: Any) -> None:
    from workbench.devices.haptic_hand.rigs.force_tracking import run_force_tracking

    run_force_tracking(REFERENCE, model, duration=SIM_TIME)


def cases(quick: bool) -> list[Case]:
    """The 5 s tracking run (target 5 s) and the network's training (target 60 s)."""
    return [
        Case(
            "haptic-force-tracking-5s",
            f"5 s force tracking at {REFERENCE} N, network feedforward + eq. 7 PID (003 Fig. 8)",
            _tracking,
            repeats=1 if quick else 3,
            target=TRACKING_TARGET,
            setup=_tracking_setup,
            warmup=False,
        ),
        Case(
            "haptic-motor-network-training",
            "fit_motor_model (64-32 tanh, <= 1000 epochs) on lever_calibration() samples",
            _train,
            repeats=1 if quick else 3,
            target=TRAINING_TARGET,
            setup=_calibration,
            warmup=False,
        ),
    ]
