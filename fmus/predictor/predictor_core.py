"""Numpy-only inference core of the LSTM acceleration predictor (no torch at run time).

The predictor FMU, the training code (parity tests, evaluation) and the benchmarks all
use this one module. The features and the domain check live in
``predictor_features.py``, the resources (``weights.npz`` + ``meta.json``: layout, checks,
writer, reader) in ``predictor_resources.py``; their public names are re-exported here.

Architecture ``"lstm"`` (our reading of the study's eight layers; see docs/training.md):
sequenceInput → fullyConnected(fc_units) → ReLU → LSTM(hidden) [× lstm_layers] →
fullyConnected(head_units) → ReLU → fullyConnected(len(horizon_s)) → regression
(half-MSE, training only); dropout before the head acts in training only.
Inputs are normalised with the training statistics in ``meta["norm"]``; outputs are
de-normalised to m/s². The core is *streaming*: one frame per :meth:`LstmPredictor.step`,
the hidden and cell states carried from the scenario start, exactly as the model was
trained (sequence-to-sequence from a zero state).

Nothing here imports ``mil``: errors are plain ``ValueError`` / ``FileNotFoundError``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

if __package__:  # in the source tree (fmus.predictor.predictor_core): from the package
    from . import predictor_features as _features
    from . import predictor_resources as _resources
else:  # a flat module inside the FMU, staged beside its siblings by fmus/build.py
    import predictor_features as _features
    import predictor_resources as _resources


def __getattr__(name: str):
    """The feature and resource modules' names stay importable from here (PEP 562)."""
    for module in (_features, _resources):
        if not name.startswith("__") and hasattr(module, name):  # never another module's dunders
            return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class LstmPredictor:
    """Streaming LSTM predictor: ``reset()`` at the scenario start, ``step()`` every frame.

    ``step`` returns the predicted SV acceleration [m/s²] at each ``horizon_s`` ahead.
    The big matrix products run in float32 (the weights' precision, 4× less memory traffic
    than float64: ~20 µs instead of ~65 µs for the 800 × 400 LSTM matrix here); biases,
    gates and states are float64. Parity with torch (float32) stays within 1e-5.
    """

    def __init__(self, weights: dict[str, np.ndarray], meta: dict):
        _resources._check_meta(meta, "meta")
        self.meta = meta
        self.features: list[str] = list(meta["features"])
        self.horizon_s: list[float] = [float(h) for h in meta["horizon_s"]]
        self.sample_time_s = float(meta["sample_time_s"])
        self.history = int(meta["history"])
        args = meta["args"]
        self.hidden = n = int(args["hidden"])
        self.lstm_layers = int(args["lstm_layers"])
        self.head_units = int(args.get("head_units", 0))
        expected = _resources.weight_shapes(len(self.features), int(args["fc_units"]), self.hidden,
                                 self.lstm_layers, len(self.horizon_s), self.head_units)
        _resources._check_weights(weights, expected, "weights")
        w = {k: np.asarray(weights[k], dtype=np.float64) for k in expected}
        norm = meta["norm"]
        self._mean = np.asarray(norm["mean"], dtype=np.float64)
        self._std = np.asarray(norm["std"], dtype=np.float64)
        self._w_in = w["fc_in.weight"]
        self._b_in = w["fc_in.bias"]
        # sigmoid(x) = (1 + tanh(x/2)) / 2: pre-scale the i, f, o rows by 1/2 so that one
        # tanh over all four gates serves them all (exact in binary floating point).
        scale = np.ones(4 * n)
        scale[:2 * n] = 0.5
        scale[3 * n:] = 0.5
        # One matrix per layer on [input, h] saves a matvec call per step.
        self._w_cat = [np.ascontiguousarray(
            (np.concatenate([w[f"lstm{i}.weight_ih"], w[f"lstm{i}.weight_hh"]], axis=1)
             * scale[:, None]).astype(np.float32)) for i in range(self.lstm_layers)]
        self._b = [w[f"lstm{i}.bias"] * scale for i in range(self.lstm_layers)]
        if self.head_units:
            self._w_mid, self._b_mid = w["head_mid.weight"], w["head_mid.bias"]
        # norm.residual: the network predicts a(t+h) − a(t); the current a is added back.
        self.residual = bool(norm.get("residual", False))
        self.domain = _features.DomainEnvelope(meta.get("domain"), len(self.features))
        self.domain_weight = 1.0  # of the last step: 1 inside the training envelope
        t_mean, t_std = float(norm["target_mean"]), float(norm["target_std"])
        self._w_out = w["head.weight"] * t_std
        self._b_out = w["head.bias"] * t_std + t_mean
        self._x_buf = [np.zeros(self._w_cat[i].shape[1], dtype=np.float32)
                       for i in range(self.lstm_layers)]
        self.reset()

    @classmethod
    def load(cls, resource_dir: str | Path) -> LstmPredictor:
        """Load ``weights.npz`` + ``meta.json`` from a folder; clear errors if missing/bad."""
        weights, meta = _resources.read_resources(resource_dir)
        try:
            return cls(weights, meta)
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(f"{Path(resource_dir)}: {exc}") from None

    # -- streaming -------------------------------------------------------------------------
    def reset(self) -> None:
        """Zero hidden and cell state (the state training starts every sequence from)."""
        self._h = [np.zeros(self.hidden) for _ in range(self.lstm_layers)]
        self._c = [np.zeros(self.hidden) for _ in range(self.lstm_layers)]
        self.steps = 0

    def get_state(self) -> dict[str, np.ndarray]:
        """Copy of the whole state: hidden ``h`` and cell ``c`` (layers × hidden), step count."""
        return {"h": np.stack(self._h).copy(), "c": np.stack(self._c).copy(),
                "steps": np.array(self.steps)}

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        shape = (self.lstm_layers, self.hidden)
        h, c = np.asarray(state["h"], dtype=np.float64), np.asarray(state["c"], dtype=np.float64)
        if h.shape != shape or c.shape != shape:
            raise ValueError(f"state: h and c must have shape {shape}, got {h.shape}, {c.shape}")
        self._h = [h[i].copy() for i in range(self.lstm_layers)]
        self._c = [c[i].copy() for i in range(self.lstm_layers)]
        self.steps = int(state.get("steps", 0))

    def step(self, raw: dict[str, float]) -> np.ndarray:
        """Feed one frame of raw inputs; return the predictions (len(horizon_s),) [m/s²]."""
        for name in _features.RAW_INPUTS:
            value = raw.get(name)
            if value is None:
                raise ValueError(f"raw input {name!r} missing (expected {list(_features.RAW_INPUTS)})")
            if not math.isfinite(value):
                raise ValueError(f"raw input {name!r} is not finite: {value}")
        _features.check_speeds(raw["v_sv_mps"], raw["v_pv_mps"])
        feats = _features.compute_features(raw, self.features)
        self.domain_weight = float(self.domain.weight(feats))
        x = (self.domain.network_input(feats) - self._mean) / self._std
        z = np.maximum(self._w_in @ x + self._b_in, 0.0)
        n = self.hidden
        for i in range(self.lstm_layers):
            buf = self._x_buf[i]
            buf[:-n] = z
            buf[-n:] = self._h[i]
            t = np.tanh(self._w_cat[i] @ buf + self._b[i])
            c = 0.5 * ((1.0 + t[n:2 * n]) * self._c[i] + (1.0 + t[:n]) * t[2 * n:3 * n])
            self._c[i] = c
            self._h[i] = z = 0.5 * (1.0 + t[3 * n:]) * np.tanh(c)
        self.steps += 1
        y = self._head(z)
        a_now = float(raw["a_sv_mps2"])
        if self.residual:
            y = y + a_now
        if self.domain_weight < 1.0:
            y = self.domain.apply(y, self.domain_weight, a_now, self.horizon_s)
        return y

    @property
    def in_domain(self) -> bool:
        """Whether the last step's features were all inside the training envelope."""
        return self.domain_weight >= 1.0

    def _head(self, z: np.ndarray) -> np.ndarray:
        if self.head_units:
            z = np.maximum(z @ self._w_mid.T + self._b_mid, 0.0)
        return z @ self._w_out.T + self._b_out

    # -- batch -----------------------------------------------------------------------------
    def predict_sequence(self, x: np.ndarray | dict[str, np.ndarray]) -> np.ndarray:
        """Predictions for whole sequences from a zero state (does not touch the stream).

        ``x``: a dict of raw input arrays of shape (T,) or (N, T), or an array of the
        model's (unnormalised) features of shape (T, F) or (N, T, F). Returns (T, H) or
        (N, T, H) [m/s²], equal to calling :meth:`step` T times after :meth:`reset`.
        """
        feats = _features.compute_features(x, self.features) if isinstance(x, dict) else \
            np.asarray(x, dtype=np.float64)
        if feats.shape[-1] != len(self.features):
            raise ValueError(f"features: last axis has {feats.shape[-1]} columns, the model "
                             f"expects {len(self.features)} ({self.features})")
        single = feats.ndim == 2
        if single:
            feats = feats[None]
        if feats.ndim != 3:
            raise ValueError(f"features: expected shape (T, F) or (N, T, F), got {feats.shape}")
        if not np.all(np.isfinite(feats)):
            raise ValueError("features: contain NaN or inf")
        n_seq, n_t, _ = feats.shape
        n = self.hidden
        x_norm = (self.domain.network_input(feats) - self._mean) / self._std
        z_all = np.maximum(x_norm @ self._w_in.T + self._b_in, 0.0)  # (N, T, fc)
        for i in range(self.lstm_layers):
            n_in = z_all.shape[-1]
            w_ih, w_hh = self._w_cat[i][:, :n_in], self._w_cat[i][:, n_in:]
            # Input part for all frames at once; same float32 products as in step().
            pre = (z_all.astype(np.float32) @ w_ih.T).astype(np.float64) + self._b[i]
            h = np.zeros((n_seq, n))
            c = np.zeros((n_seq, n))
            out = np.empty((n_seq, n_t, n))
            for t_idx in range(n_t):
                t = np.tanh(pre[:, t_idx] + h.astype(np.float32) @ w_hh.T)
                c = 0.5 * ((1.0 + t[:, n:2 * n]) * c + (1.0 + t[:, :n]) * t[:, 2 * n:3 * n])
                h = 0.5 * (1.0 + t[:, 3 * n:]) * np.tanh(c)
                out[:, t_idx] = h
            z_all = out
        y = self._head(z_all)
        if self.residual or self.domain.enabled:
            if isinstance(x, dict):
                a_now = np.asarray(x["a_sv_mps2"], dtype=np.float64).reshape(n_seq, n_t)
            elif "a_sv_mps2" in self.features:
                a_now = feats[..., self.features.index("a_sv_mps2")]
            else:
                raise ValueError("a residual or domain-checked model needs the raw input "
                                 "a_sv_mps2: pass a dict of raw inputs")
            if self.residual:
                y = y + a_now[..., None]
            if self.domain.enabled:
                y = self.domain.apply(y, self.domain.weight(feats), a_now, self.horizon_s)
        return y[0] if single else y
