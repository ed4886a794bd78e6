"""Grip-state networks of 000 (``ffa_hand.grip_networks``): inference and training.

"grip-<kind>-inference-1-window" (kind lstm, siamese, triplet): one 50 x 20 taxel window (plus
the reference windows for siamese/triplet) through the network, batch 1, no gradients, one CPU
thread, as the closed-loop estimator at 100 Hz runs it; per window (200 calls per repeat).
Target 1 ms (issue 9). "grip-<kind>-inference-1-window-cached-references" (siamese, triplet):
the same with the reference windows encoded once (``from_encodings``).
"grip-<kind>-train-full-protocol": :func:`~workbench.devices.ffa_hand.grip_training.train` on a
synthetic set of the full protocol's size (windows at the analysis's stride
:data:`TRAIN_STRIDE` = 2) for ``TIMED_EPOCHS`` epochs on a fraction of the set (all of it unless
``--quick``), the time scaled linearly to the whole set and to ``DEFAULT_EPOCHS`` epochs.
Target 180 s per network on a 2-core machine (issue 9); 1 thread. The set's sizes per network:
``urdf/ffa_hand/README.md``, "Networks benchmark".
"""

from __future__ import annotations

import contextlib
import importlib.util
from typing import Any

import numpy as np

from workbench.core.bench import Case

WINDOW = 50  # [samples] 000
TAXELS = 20
WINDOWS_PER_TRIAL = 250  # ~3 s trial at 100 Hz minus the window, stride 1
#: [samples] window stride of the full run (analyses/ffa_hand/grip_state_networks.py FULL_STRIDE):
#: stride
#: 1 (every start) took 93 / 296 / 202 s for lstm / siamese / triplet on 2026-12-18, so the
#: analysis trains at stride 2 (windows still overlap in 48 of 50 samples)
TRAIN_STRIDE = 2
LSTM_TRIALS = 10 * 3 * 4 + 10 * 3 * 1  # 150
QUERY_TRIALS = 8 * 3 * 4 + 10 * 3 * 1  # 126 (objects 19, 20 are the references)
EXAMPLES = {  # at stride 1; the training cases use 1 / TRAIN_STRIDE of them
    "lstm": LSTM_TRIALS * WINDOWS_PER_TRIAL,  # 37,500 windows
    "siamese": 2 * QUERY_TRIALS * WINDOWS_PER_TRIAL,  # 63,000 pairs
    "triplet": QUERY_TRIALS * WINDOWS_PER_TRIAL,  # 31,500 triplets
}
BRANCHES = {"lstm": 1, "siamese": 2, "triplet": 3}
TIMED_EPOCHS = 1
INFERENCE_CALLS = 200
INFERENCE_TARGET = 1e-3  # [s] per window, issue 9
TRAIN_TARGET = 180.0  # [s] per network, issue 9


@contextlib.contextmanager
def _one_thread():
    import torch

    old = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(old)


def _synthetic_windows(m: int, seed: int) -> np.ndarray:
    """(m, 50, 20) float32 taxel-like windows [V]: slow drifts plus noise, cut from trials."""
    rng = np.random.default_rng(seed)
    n_trials = -(-m // WINDOWS_PER_TRIAL)
    t = np.arange(WINDOWS_PER_TRIAL + WINDOW - 1) / 100.0
    out = np.empty((n_trials * WINDOWS_PER_TRIAL, WINDOW, TAXELS), dtype=np.float32)
    for i in range(n_trials):
        level = rng.uniform(0.2, 2.0, TAXELS)
        trial = level * (1 - np.exp(-t[:, None] / 0.3)) + 0.02 * rng.standard_normal(
            (t.size, TAXELS)
        )
        view = np.lib.stride_tricks.sliding_window_view(trial, WINDOW, axis=0)
        out[i * WINDOWS_PER_TRIAL : (i + 1) * WINDOWS_PER_TRIAL] = np.moveaxis(view, -1, 1)
    return out[:m]


def _inference_setup(kind: str):
    def setup() -> Any:
        import torch

        from workbench.devices.ffa_hand.grip_networks import build_network

        torch.manual_seed(0)
        model = build_network(kind).eval()
        windows = [torch.from_numpy(_synthetic_windows(1, seed=i)) for i in range(BRANCHES[kind])]
        return model, windows

    return setup


def _infer(state: Any) -> None:
    import torch

    model, windows = state
    with _one_thread(), torch.no_grad():
        for _ in range(INFERENCE_CALLS):
            model.probabilities(model(*windows))


def _infer_cached(state: Any) -> None:
    """One encoder pass per query window; the references' encodings computed once (a live
    stream's reference trial is known in advance)."""
    import torch

    model, windows = state
    with _one_thread(), torch.no_grad():
        refs = [model.encoder(w) for w in windows[1:]]
        for _ in range(INFERENCE_CALLS):
            model.probabilities(model.from_encodings(model.encoder(windows[0]), *refs))


def _train_setup(kind: str, fraction: float):
    def setup() -> Any:
        from workbench.devices.ffa_hand.grip_networks import build_network
        from workbench.devices.ffa_hand.grip_training import train

        m = max(1, round(EXAMPLES[kind] / TRAIN_STRIDE * fraction))
        xs = [_synthetic_windows(m, seed=10 * i + 1) for i in range(BRANCHES[kind])]
        rng = np.random.default_rng(3)
        if kind == "lstm":
            y = rng.integers(0, 3, m)
        elif kind == "siamese":
            y = rng.integers(0, 2, m)
        else:
            y = rng.integers(0, 2, (m, 2)).astype(np.float32)
        inputs = xs[0] if kind == "lstm" else tuple(xs)
        model = build_network(kind)
        # untimed warm-up (first-call allocations, oneDNN primitives) on a few batches
        head = inputs[:512] if kind == "lstm" else tuple(x[:512] for x in inputs)
        train(model, head, y[:512], epochs=1, seed=0, val_fraction=0.2, patience=None)
        return model, inputs, y

    return setup


def _train(state: Any) -> None:
    from workbench.devices.ffa_hand.grip_training import train

    model, inputs, y = state
    train(model, inputs, y, epochs=TIMED_EPOCHS, seed=0, val_fraction=0.2, patience=None)


def cases(quick: bool) -> list[Case]:
    """Per-window inference of each network (target 1 ms) and full-protocol training (3 min).

    Without torch (the ``learning`` extra) there is nothing to time: no cases.
    """
    if importlib.util.find_spec("torch") is None:
        return []
    from workbench.devices.ffa_hand.grip_training import DEFAULT_EPOCHS

    out = []
    for kind in ("lstm", "siamese", "triplet"):
        out.append(
            Case(
                f"grip-{kind}-inference-1-window",
                f"{kind} network on one 50 x 20 taxel window (batch 1, 1 thread), per window",
                _infer,
                repeats=3 if quick else 10,
                target=INFERENCE_TARGET,
                scale=1.0 / INFERENCE_CALLS,
                setup=_inference_setup(kind),
            )
        )
        if kind != "lstm":
            out.append(
                Case(
                    f"grip-{kind}-inference-1-window-cached-references",
                    f"{kind}: one query window's encoder pass + head, reference encodings "
                    "computed once (batch 1, 1 thread), per window",
                    _infer_cached,
                    repeats=3 if quick else 10,
                    target=INFERENCE_TARGET,
                    scale=1.0 / INFERENCE_CALLS,
                    setup=_inference_setup(kind),
                )
            )
    fraction = 0.05 if quick else 1.0
    for kind in ("lstm", "siamese", "triplet"):
        out.append(
            Case(
                f"grip-{kind}-train-full-protocol",
                f"train {kind}: {DEFAULT_EPOCHS} epochs on {EXAMPLES[kind] // TRAIN_STRIDE} "
                f"examples (stride {TRAIN_STRIDE}) "
                f"(timed: {TIMED_EPOCHS} epoch on {fraction:.0%} of them, scaled)",
                _train,
                repeats=1,
                target=TRAIN_TARGET,
                scale=DEFAULT_EPOCHS / TIMED_EPOCHS / fraction,
                setup=_train_setup(kind, fraction),
                warmup=False,
            )
        )
    return out
