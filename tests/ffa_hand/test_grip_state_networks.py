"""The grip-state-networks analysis (issue 9) run --quick, and the LSTM predictor adapter."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

torch = pytest.importorskip("torch")

from analysis_runs import reproduce_quick, run_summary  # noqa: E402

from workbench.devices.ffa_hand.grip_networks import build_network  # noqa: E402
from workbench.devices.ffa_hand.grip_predictor import LSTMPredictor  # noqa: E402
from workbench.devices.ffa_hand.grip_training import load_model, predict  # noqa: E402

CONDITIONS = {
    "open loop 50 kPa",
    "feedback, lift continues",
    "feedback, set down and lift again",
    "open loop 120 kPa",
}


def test_predictor_matches_predict_and_checks_its_input() -> None:
    torch.manual_seed(0)
    model = build_network("lstm")
    adapter = LSTMPredictor(model)
    windows = np.random.default_rng(0).uniform(0, 3, size=(4, 50, 20)).astype(np.float32)
    batch = predict(model, windows)
    for k in range(4):
        p = adapter(windows[k])
        assert p.shape == (3,) and p.dtype == np.float64
        assert math.isclose(float(p.sum()), 1.0, rel_tol=1e-6)
        np.testing.assert_allclose(p, batch[k], rtol=1e-5, atol=1e-6)
    assert adapter.calls == 4
    with pytest.raises(ValueError, match="window"):
        adapter(windows[0][:49])
    with pytest.raises(ValueError, match="lstm"):
        LSTMPredictor(build_network("siamese"))


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory: pytest.TempPathFactory):
    session = reproduce_quick(tmp_path_factory, ["grip-state-networks"])
    return run_summary(session, "grip-state-networks")


def test_quick_run_comparisons_weights_and_closed_loop(quick_run) -> None:
    run_dir, summary = quick_run
    assert summary["status"] == "ok"
    quantities = {c["quantity"]: c for c in summary["comparisons"]}
    for kind in ("lstm", "siamese", "triplet"):
        for q in (
            f"{kind}: overall accuracy (mean over Fig. 9 cells)",
            f"{kind}: accuracy at 120 kPa minus at 50 kPa",
            f"{kind}: object 5's rank by accuracy (1 = lowest)",
        ):
            assert q in quantities, q
            assert math.isfinite(float(quantities[q]["measured"])), q
    for condition in ("feedback, lift continues", "feedback, set down and lift again"):
        for q in (
            f"objects dropped: 50 kPa open loop minus {condition}",
            f"mean supply set point, {condition}",
        ):
            assert math.isfinite(float(quantities[q]["measured"])), q

    # saved weights reload and predict like the run's own check
    assert summary["metrics"]["reload_identical"] is True
    weights = sorted((run_dir / "models").glob("*.pt"))
    assert {p.name for p in weights} == {"lstm_seed0.pt", "siamese_seed0.pt", "triplet_seed0.pt"}
    loaded = load_model(run_dir / "models" / "lstm_seed0.pt")
    prov = loaded.metadata["provenance"]
    assert prov["network"] == "lstm" and prov["stride"] == 10 and prov["epochs"] == 2
    assert len(prov["dataset_fingerprint"]) == 64
    probs = LSTMPredictor(loaded.model)(np.zeros((50, 20), dtype=np.float32))
    assert probs.shape == (3,) and np.all(np.isfinite(probs))

    cells = pd.read_csv(run_dir / "accuracy_cells.csv")
    assert set(cells.network) == {"lstm", "siamese", "triplet"}
    assert cells.accuracy.between(0, 1).all()
    loop = pd.read_csv(run_dir / "closed_loop.csv")
    assert set(loop.condition) == CONDITIONS
    assert set(loop.object) == {19, 20}
    assert (loop[loop.condition == "open loop 120 kPa"].mean_set_point_kpa == 120).all()
    fb = loop[loop.condition.str.startswith("feedback")]
    assert fb.mean_set_point_kpa.between(50, 120).all()
    assert not loop.truncated.any()
    assert (run_dir / "accuracy_fig9.png").is_file()
    assert (run_dir / "closed_loop_traces.png").is_file()


def test_without_torch_the_cli_names_the_extra(tmp_path) -> None:
    """In a fresh interpreter where `import torch` fails, `workbench run grip-state-networks`
    fails with a message naming the extra (a subprocess: this one already holds torch)."""
    code = (  # a finder that fails every torch import, as when torch is not installed
        "import sys\n"
        "class NoTorch:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] == 'torch':\n"
        "            raise ModuleNotFoundError(f'No module named {name!r}')\n"
        "sys.meta_path.insert(0, NoTorch())\n"
        "from workbench.core.cli import main\n"
        f"raise SystemExit(main(['run', 'grip-state-networks', '--quick', '--out', "
        f"{str(tmp_path)!r}, '--no-progress']))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 1, done.stderr
    assert "`learning` extra" in done.stderr and 'pip install ".[learning]"' in done.stderr
