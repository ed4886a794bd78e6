"""SoftDelta analyses end to end (--quick): stiffness maps, static validation, min-jerk."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from analysis_runs import reproduce_quick, run_summary

NAMES = ("softdelta-cartesian-stiffness", "softdelta-static-validation", "softdelta-min-jerk")


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return reproduce_quick(tmp_path_factory, NAMES)


_summary = run_summary


def _rows(summary: dict) -> dict[str, dict]:
    return {r["quantity"]: r for r in summary["comparisons"]}


def test_stiffness_maps(session: Path) -> None:
    run_dir, summary = _summary(session, "softdelta-cartesian-stiffness")
    table = pd.read_csv(run_dir / "stiffness_maps.csv")
    assert len(table) == 2 * 81 and (run_dir / "stiffness_maps.png").stat().st_size > 50_000
    centre = table[(table.dx_mm.abs() < 1e-9) & (table.dy_mm.abs() < 1e-9)].set_index("preset")
    # symmetric pose: isotropic in x-y; the stiff preset is several times stiffer
    for preset in ("soft", "stiff"):
        row = centre.loc[preset]
        assert row.Kxx_N_per_m == pytest.approx(row.Kyy_N_per_m, rel=1e-9)
        assert row.Kzz_N_per_m > 5.0 * row.Kxx_N_per_m  # the delta is stiff vertically
    assert centre.loc["stiff"].Kxx_N_per_m > 4.0 * centre.loc["soft"].Kxx_N_per_m
    rows = _rows(summary)
    assert rows["qbmove maximum joint stiffness (preset saturation)"]["verdict"] == "agrees"
    eig = summary["metrics"]["design: achieved eigenvalues of K_C [N/m]"]
    assert min(eig) == pytest.approx(100.0, rel=1e-4)  # the softest design sits on the bound


def test_static_validation(session: Path) -> None:
    run_dir, summary = _summary(session, "softdelta-static-validation")
    table = pd.read_csv(run_dir / "static_validation.csv")
    assert len(table) == 25  # quick: 5 x 5, soft preset only
    rows = _rows(summary)
    assert rows["soft: |dx| at the peak P_n"]["verdict"] == "agrees"
    trend = rows["soft: Spearman correlation of P_n with |dx| (error grows with displacement)"]
    assert trend["verdict"] == "agrees"
    mean = rows["soft: mean P_n over the grid"]
    assert mean["verdict"] == "shown" and 0.05 < mean["measured"] < 1.24
    assert summary["metrics"]["soft: max settling residual [N]"] < 1e-3


def test_min_jerk(session: Path) -> None:
    run_dir, summary = _summary(session, "softdelta-min-jerk")
    assert all(r["verdict"] == "agrees" for r in summary["comparisons"])
    # piecewise-constant jerk on 150 intervals (quick): O(dt^2) from the quintic, 1.2e-5 rad
    assert summary["metrics"]["QP without limits vs closed form: max |dq| [rad]"] < 5e-5
    limited = summary["metrics"]["speed-limited QP: max knot speed [rad/s]"]
    assert limited <= 0.8 * 1.875 * (0.7854 + 0.2443) / 1.5 + 1e-6
    profiles = pd.read_csv(run_dir / "min_jerk_profiles.csv")
    assert set(profiles.trajectory) == {
        "quintic",
        "qp_unconstrained",
        "qp_speed_limited",
        "qp_via_point",
    }
