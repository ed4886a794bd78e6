"""BCL-13: raw vs Kalman-filtered joint angle and the smoothing/lag trade-off (002 §III-A, Fig. 8).

Thin script: the study is ``workbench.devices.bcl13.rigs.filtering`` on a synthetic recording of
the index-middle gesture (``workbench.devices.bcl13.rigs.leap_synthetic``, the run's seed), so
the true angle is known; the filter is ``workbench.devices.bcl13.systems.kalman_filter`` (002
eqs. 1-4); figures and tables in ``workbench.devices.bcl13.figures`` and ``.tables``.
"""

from __future__ import annotations

import numpy as np

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.bcl13 import figures, tables
from workbench.devices.bcl13.rigs.filtering import FIG8_CHANNEL, filter_study, white_noise_gain
from workbench.devices.bcl13.systems.kalman_filter import (
    PAPER_DT,
    PAPER_R,
    PAPER_SIGMA2,
    process_noise,
    steady_state_gain,
)

NAME = "bcl13-kalman-filter"
TITLE = "BCL-13: Kalman filtering of the tracked joint angle (raw vs filtered, trade-off)"
REPRODUCES = "002 §III-A Fig. 8: the filtered angle matches the data and smooths the tremor"
DESCRIPTION = "Constant-velocity Kalman filter (dt 20 ms, sigma^2 1e5, R 0.1) on a Leap channel."
ORDER = 80


def run(run: Run) -> None:
    sweep = (1e3, 1e4, 1e5, 1e6) if run.quick else (1e2, 1e3, 1e4, 1e5, 1e6, 1e7)
    study = filter_study(seed=run.seed, sigma2_values=sweep)
    K, _ = steady_state_gain(PAPER_DT, PAPER_SIGMA2, PAPER_R)
    gain = white_noise_gain()
    run.record_params(
        "kalman", {"dt_s": PAPER_DT, "sigma2": PAPER_SIGMA2, "R": PAPER_R, "channel": FIG8_CHANNEL}
    )
    deg = np.degrees
    rows = tables.sigma2_sweep_table(study)
    run.figure(
        figures.kalman_filter_figure(study, rows, PAPER_SIGMA2),
        "fig8_kalman_filter",
        "Raw vs filtered middle-finger PIP angle (002 Fig. 8) and the sigma^2 trade-off between "
        "smoothing (error while the finger is still) and lag.",
    )
    table = rows.assign(noise_deg=deg(rows.noise_rad), rms_deg=deg(rows.rms_rad))
    run.table(table, "sigma2_sweep", "Noise, lag and RMS error per sigma^2 (R 0.1, dt 20 ms).")
    q = process_noise(PAPER_DT, PAPER_SIGMA2)
    run.metric("Q11 = sigma^2 dt^4 / 4 [rad^2]", float(q[0, 0]))
    run.metric("steady-state gain K (position, velocity [1/s])", [float(K[0]), float(K[1])])
    for quantity, value, unit in (
        ("update period dt", PAPER_DT, "s"),
        ("process variance sigma^2", PAPER_SIGMA2, "rad^2/s^4"),
        ("measurement variance R", PAPER_R, "rad^2"),
    ):
        run.compare(quantity=f"filter setting: {quantity}", measured=value, paper=value,
                    unit=unit, kind="reference", role="calibrated",
                    source="002 §III-A (the paper's settings, used as inputs)")  # fmt: skip
    run.metric("tracked RMS error vs the true angle, raw [deg]", float(deg(study.rms_raw)))
    run.metric(
        "tracked RMS error vs the true angle, filtered [deg]", float(deg(study.rms_filtered))
    )
    run.metric("RMS error while still, raw [deg]", float(deg(study.noise_raw)))
    run.metric("RMS error while still, filtered [deg]", float(deg(study.noise_filtered)))
    run.metric("jitter variance kept (still frames)", (study.noise_filtered / study.noise_raw) ** 2)
    run.metric("steady-state white-noise variance gain sum h_k^2", gain)
    run.metric("lag of the filtered angle behind the true angle [ms]", study.lag_filtered * 1e3)
    run.note(
        f"Q = sigma^2 [[dt^4/4, dt^3/2], [dt^3/2, dt^2]]: 002 eq. 3 prints '1/t dt^4', a slip for "
        f"1/4 (G = [dt^2/2, dt] of eq. 2). Steady-state K = ({K[0]:.3f}, {K[1]:.2f} 1/s). "
        f"The filter keeps {(study.noise_filtered / study.noise_raw) ** 2:.3f} of the tracker's "
        f"jitter variance (white-noise theory {gain:.3f}) and lags the true angle by "
        f"{study.lag_filtered * 1e3:.0f} ms; RMS error vs the truth {deg(study.rms_raw):.2f} deg "
        f"raw -> {deg(study.rms_filtered):.2f} deg filtered. The paper gives no numbers for "
        "these; they are the model's."
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
