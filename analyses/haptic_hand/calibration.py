"""Haptic hand: FlexiForce calibration from weights (003 Fig. 4) and the motor network (Fig. 6, 7).

Thin script: the rigs are ``workbench.devices.haptic_hand.rigs.calibration``, the network
``workbench.devices.haptic_hand.motor_model``; figures and tables in
``workbench.devices.haptic_hand.figures`` and ``.tables``.
"""

from __future__ import annotations

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.haptic_hand import figures, tables
from workbench.devices.haptic_hand.motor_model import fit_motor_model
from workbench.devices.haptic_hand.params.sensors import FlexiForceParams
from workbench.devices.haptic_hand.rigs.calibration import (
    LEVER_LENGTH,
    lever_calibration,
    weight_calibration,
)

NAME = "haptic-hand-calibration"
TITLE = "Haptic hand: FlexiForce voltage-force calibration and the motor network"
REPRODUCES = "003 §III-A Fig. 4 (eq. 4 fit), §III-B Fig. 6 (lever data), Fig. 7 (network)"
DESCRIPTION = "Fit eq. 4 to simulated weights; identify current(torque) with a 64-32 tanh MLP."
ORDER = 70

PAPER_COEFFICIENTS = (0.0043, 0.2207, -0.3724)  # (a [V/N^2], b [V/N], c [V]), 003 eq. 4


def run(run: Run) -> None:
    seed = run.seed
    steps = 30 if run.quick else 60
    epochs = 300 if run.quick else 1000
    run.record_params(
        "calibration",
        {"lever_m": LEVER_LENGTH, "steps": steps, "max_epochs": epochs, "seed": seed},
    )

    # Fig. 4: weights on the pad -> mean voltage -> quadratic fit
    cal = weight_calibration(seed=seed)
    run.figure(figures.calibration_figure(cal), "fig4_calibration",
               "Voltage-force calibration (003 Fig. 4) on the model.")  # fmt: skip
    run.table(tables.calibration_points_table(cal), "fig4_points", "Calibration points.")
    for name, value, paper in zip("abc", cal.coefficients, PAPER_COEFFICIENTS, strict=True):
        run.compare(
            quantity=f"eq. 4 coefficient {name} fitted to simulated weights",
            measured=value,
            paper=paper,
            unit={"a": "V/N^2", "b": "V/N", "c": "V"}[name],
            tolerance=0.05 * abs(paper),
            role="calibrated",
            source="003 §III-A eq. 4",
            note="The simulated sensor follows the paper's eq. 4 (plus noise, drift, dead zone "
            "and ADC): agreement checks the calibration pipeline, not the physics.",
        )
    run.metric("eq. 4 fit residual RMS [V]", cal.residual_rms)

    # Fig. 6: lever rig; Fig. 7: network
    data = lever_calibration(steps, seed=seed)
    model = fit_motor_model(data.torque_measured, data.current, seed=seed, max_epochs=epochs)
    run.figure(figures.lever_data_figure(data), "fig6_lever_data",
               "Step-current excitation on the lever rig (003 Fig. 6).")  # fmt: skip
    run.figure(figures.network_figure(data, model), "fig7_network",
               "Network prediction on the 15 % test split (003 Fig. 7).")  # fmt: skip
    run.metric("network test RMSE [A]", model.test_rmse)
    run.metric("linear tau = K I test RMSE [A]", model.linear_test_rmse)
    run.metric("linear K [N m/A]", model.linear_gain)
    run.metric("network epochs (validation stopping)", model.epochs)
    run.metric("lever samples (outside the dead zone)", int(data.time.size))
    run.compare(
        quantity="network / linear-model test RMSE (the relation is not tau = K I)",
        measured=model.test_rmse / model.linear_test_rmse,
        paper=1.0,
        unit="",
        kind="at_most",
        role="reproduced",
        source="003 §III-B (the torque-current function 'is not linear', eq. 5)",
        note="The paper gives no RMSE; 1.0 is the workbench's threshold: the network must beat "
        "the linear fit on held-out samples.",
    )
    run.note(
        f"Network (64-32 tanh, z-scored, 70/15/15, lr 1e-3, <= {epochs} epochs): test RMSE "
        f"{model.test_rmse * 1e3:.1f} mA against {model.linear_test_rmse * 1e3:.1f} mA for "
        f"tau = K I (K = {model.linear_gain:.3f} N m/A); the noise of the sensor-derived "
        f"torque makes both predictions noisy, as in 003 Fig. 7. Sensor: "
        f"{FlexiForceParams().noise_std * 1e3:.0f} mV noise, drift under load."
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
