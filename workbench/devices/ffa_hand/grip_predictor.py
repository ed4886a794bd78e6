"""A trained grip-state LSTM as the predictor callable of the closed loop (issue 9).

``workbench.devices.ffa_hand.systems.grip_state_estimator.GripStateEstimator`` (and through it
``workbench.devices.ffa_hand.rigs.grasp_lift.run_grasp_lift(config, predictor=...)``) takes a
callable that maps
one (50, 20) window of taxel voltages [V], oldest sample first, to the 3 probabilities of the grip
states (0 stable, 1 shifting, 2 slipping). :class:`LSTMPredictor` wraps a trained
:class:`~workbench.devices.ffa_hand.grip_networks.LSTMClassifier` as such a callable: the window is
fed as a
batch of one (1, 50, 20) float32, the network's softmax is returned as a (3,) float64 array. It
runs without gradients in eval mode, so it is deterministic for given weights and thread count.

Only the LSTM classifier is wrapped: the Siamese and triplet networks need reference windows
time-aligned with the query (``workbench.devices.ffa_hand.grip_pairs``), which a live stream does
not have.

Importing this module needs torch (the ``learning`` extra).
"""

from __future__ import annotations

import numpy as np

from workbench.devices.ffa_hand.grip_networks import N_TAXELS, GripNetwork, require_torch

torch = require_torch()

WINDOW = 50  # [samples] the networks' window, 000 (0.5 s at 100 Hz)


class LSTMPredictor:
    """Callable (50, 20) taxel window [V] -> (3,) grip-state probabilities of a trained LSTM.

    Args:
        model: a trained ``LSTMClassifier`` (kind "lstm"); put in eval mode.
        window: [samples] the window length the callable accepts (default 50).

    Attributes:
        calls: number of windows predicted so far (for timing per call).
    """

    def __init__(self, model: GripNetwork, window: int = WINDOW) -> None:
        if not isinstance(model, GripNetwork) or model.kind != "lstm":
            raise ValueError(
                "LSTMPredictor: model must be a trained grip-state LSTM (kind 'lstm'), got "
                f"{getattr(model, 'kind', type(model).__name__)!r}."
            )
        self.model = model.eval()
        self.window = int(window)
        self.calls = 0

    def __call__(self, window: np.ndarray) -> np.ndarray:
        x = np.asarray(window, dtype=np.float32)
        if x.shape != (self.window, N_TAXELS):
            raise ValueError(
                f"LSTMPredictor: window must be ({self.window}, {N_TAXELS}) taxel voltages [V], "
                f"got shape {x.shape}."
            )
        with torch.no_grad():
            logits = self.model(torch.from_numpy(np.ascontiguousarray(x))[None])
            p = self.model.probabilities(logits)[0]
        self.calls += 1
        return p.numpy().astype(np.float64)
