"""Numpy-only inference core of the LSTM acceleration predictor (no torch at run time).

The predictor FMU, the training code (parity tests, evaluation) and the benchmarks all
use this one module. Resources are ``weights.npz`` + ``meta.json`` in one folder, written
by :func:`save_resources` (``training/export.py`` exports a trained torch model through it;
:func:`write_random_resources` makes an untrained set of the right shapes for tests).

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

import json
import math
from pathlib import Path

import numpy as np

#: Every feature the core can compute, in a fixed order (docs/contracts.md).
FEATURE_VOCABULARY: tuple[str, ...] = (
    "x_sv_m",
    "x_pv_m",
    "v_sv_mps",
    "v_pv_mps",
    "d_m",
    "v_rel_mps",
    "a_sv_mps2",
    "thw_s",
    "ttc_inv_1ps",
    "d_clip_m",
    "thw_inv_1ps",
    "ttc_inv_clip_1ps",
)
#: The raw inputs the FMU receives each step; every feature derives from these.
RAW_INPUTS: tuple[str, ...] = ("x_sv_m", "v_sv_mps", "a_sv_mps2", "x_pv_m", "v_pv_mps", "d_m")
#: The study's five inputs (X_sv, X_pv, V_sv, V_pv, d).
STUDY_FEATURES: tuple[str, ...] = ("x_sv_m", "x_pv_m", "v_sv_mps", "v_pv_mps", "d_m")
#: Relative, position-free quantities plus the SV's own acceleration (the predictor
#: shipped before the bounded set; thw_s grows without bound at standstill).
RELATIVE_FEATURES: tuple[str, ...] = (
    "d_m",
    "v_rel_mps",
    "v_sv_mps",
    "a_sv_mps2",
    "thw_s",
    "ttc_inv_1ps",
)
#: Our default: the same information in quantities that stay bounded at standstill and in
#: free flow (inverse headway instead of headway, clipped distance and inverse TTC).
BOUNDED_FEATURES: tuple[str, ...] = (
    "d_clip_m",
    "v_rel_mps",
    "v_sv_mps",
    "a_sv_mps2",
    "thw_inv_1ps",
    "ttc_inv_clip_1ps",
)
DEFAULT_FEATURES = BOUNDED_FEATURES
SAMPLE_TIME_S = 0.04  # highD's 25 Hz
#: Prediction times: the next frame, then the MPC grid 0.1 … 3.0 s (contract, K = 30).
DEFAULT_HORIZON_S: tuple[float, ...] = (0.04,) + tuple(round(0.1 * i, 1) for i in range(1, 31))

_V_FLOOR_MPS = 0.1  # keeps thw finite at standstill (contract)
_D_FLOOR_M = 0.1  # keeps 1/ttc finite at contact (contract)
#: Bounds of the bounded features (contract, docs/contracts.md): beyond 150 m the PV hardly
#: matters to the SV; 1/THW of 4 1/s is a 0.25 s headway, 1/TTC of 2 1/s a 0.5 s TTC.
D_CLIP_M = 150.0
THW_INV_MAX_1PS = 4.0
TTC_INV_MAX_1PS = 2.0
_D_FLOOR_BOUNDED_M = 0.5
#: Measured speeds may read slightly reversed at standstill (real highD: down to about
#: -0.09 m/s); speeds down to -SPEED_TOLERANCE_MPS are treated as 0, lower ones are
#: impossible for a vehicle moving forwards and refused.
SPEED_TOLERANCE_MPS = 0.5

WEIGHTS_FILE = "weights.npz"
META_FILE = "meta.json"


def compute_features(
    raw: dict[str, np.ndarray | float], features: list[str] | tuple[str, ...] | None = None
) -> np.ndarray:
    """Features from raw inputs, the one implementation used by training and the FMU.

    ``raw`` maps each name of :data:`RAW_INPUTS` to an array (any shape, all the same) or a
    float. Returns an array of shape ``raw_shape + (len(features),)`` with the columns in
    the order of ``features`` (default: the whole :data:`FEATURE_VOCABULARY`).
    thw = d / max(v_sv, 0.1); ttc_inv = max(v_sv − v_pv, 0) / max(d, 0.1); v_rel = v_pv − v_sv;
    d_clip = clip(d, 0, 150); thw_inv = clip(v_sv / max(d, 0.5), 0, 4);
    ttc_inv_clip = clip(max(v_sv − v_pv, 0) / max(d, 0.5), 0, 2). Speeds are clamped at 0
    first (measurement noise at standstill; :data:`SPEED_TOLERANCE_MPS`).
    """
    names = FEATURE_VOCABULARY if features is None else tuple(features)
    unknown = [n for n in names if n not in FEATURE_VOCABULARY]
    if unknown:
        raise ValueError(
            f"unknown feature(s) {unknown}; the vocabulary is {list(FEATURE_VOCABULARY)}"
        )
    missing = [n for n in RAW_INPUTS if n not in raw]
    if missing:
        raise ValueError(f"raw inputs missing: {missing} (expected {list(RAW_INPUTS)})")
    x_sv = np.asarray(raw["x_sv_m"], dtype=np.float64)
    v_sv = np.maximum(np.asarray(raw["v_sv_mps"], dtype=np.float64), 0.0)
    a_sv = np.asarray(raw["a_sv_mps2"], dtype=np.float64)
    x_pv = np.asarray(raw["x_pv_m"], dtype=np.float64)
    v_pv = np.maximum(np.asarray(raw["v_pv_mps"], dtype=np.float64), 0.0)
    d = np.asarray(raw["d_m"], dtype=np.float64)
    d_bounded = np.maximum(d, _D_FLOOR_BOUNDED_M)
    columns = {
        "x_sv_m": lambda: x_sv,
        "x_pv_m": lambda: x_pv,
        "v_sv_mps": lambda: v_sv,
        "v_pv_mps": lambda: v_pv,
        "d_m": lambda: d,
        "v_rel_mps": lambda: v_pv - v_sv,
        "a_sv_mps2": lambda: a_sv,
        "thw_s": lambda: d / np.maximum(v_sv, _V_FLOOR_MPS),
        "ttc_inv_1ps": lambda: np.maximum(v_sv - v_pv, 0.0) / np.maximum(d, _D_FLOOR_M),
        "d_clip_m": lambda: np.clip(d, 0.0, D_CLIP_M),
        "thw_inv_1ps": lambda: np.minimum(v_sv / d_bounded, THW_INV_MAX_1PS),
        "ttc_inv_clip_1ps": lambda: np.minimum(np.maximum(v_sv - v_pv, 0.0) / d_bounded,
                                               TTC_INV_MAX_1PS),
    }
    shape = np.broadcast_shapes(x_sv.shape, v_sv.shape, a_sv.shape, x_pv.shape, v_pv.shape, d.shape)
    return np.stack([np.broadcast_to(columns[n](), shape) for n in names], axis=-1)


class DomainEnvelope:
    """Per-feature range of the training data and the fallback outside it (``meta["domain"]``).

    ``meta["domain"] = {"min": [...], "max": [...], "margin": [...]}``, one entry per
    feature. :meth:`weight` is 1 inside [min, max] and falls linearly to 0 as the feature
    furthest outside goes ``margin`` beyond it; predictions are then blended towards
    persistence (the current acceleration held): ``w · LSTM + (1 − w) · a(t)``. Without a
    ``domain`` entry (resources made before it existed) the weight is always 1.
    """

    def __init__(self, domain: dict | None, n_features: int):
        self.enabled = domain is not None
        if domain is None:
            self.lo = np.full(n_features, -np.inf)
            self.hi = np.full(n_features, np.inf)
            self.margin = np.ones(n_features)
            return
        arrays = []
        for k in ("min", "max", "margin"):
            v = domain.get(k) if isinstance(domain, dict) else None
            if not isinstance(v, list) or len(v) != n_features:
                raise ValueError(f"domain.{k}: expected a list of {n_features} numbers")
            arrays.append(np.asarray(v, dtype=np.float64))
        self.lo, self.hi, self.margin = arrays
        if np.any(self.lo > self.hi) or np.any(~(self.margin > 0)):
            raise ValueError("domain: need min <= max and margin > 0 for every feature")

    def weight(self, feats: np.ndarray) -> np.ndarray:
        """Blend weight of the network in [0, 1] for features of shape (..., F)."""
        excess = np.maximum(self.lo - feats, feats - self.hi) / self.margin
        return np.clip(1.0 - np.max(np.maximum(excess, 0.0), axis=-1), 0.0, 1.0)


def fit_domain(features: np.ndarray) -> dict:
    """``meta["domain"]`` from the training frames (N, F): their range, margin half a std."""
    std = features.std(axis=0)
    return {"min": features.min(axis=0).tolist(), "max": features.max(axis=0).tolist(),
            "margin": np.maximum(0.5 * std, 1e-3).tolist(), "fallback": "persistence"}


def blend_to_persistence(pred: np.ndarray, weight: np.ndarray | float,
                         a_now: np.ndarray | float) -> np.ndarray:
    """``w · pred + (1 − w) · a(t)`` over the horizon axis (the last one)."""
    w = np.asarray(weight, dtype=np.float64)[..., None]
    return w * pred + (1.0 - w) * np.asarray(a_now, dtype=np.float64)[..., None]


def check_speeds(v_sv_mps: float, v_pv_mps: float) -> None:
    """Refuse only impossible speeds: below -SPEED_TOLERANCE_MPS (see there)."""
    for name, v in (("v_sv_mps", v_sv_mps), ("v_pv_mps", v_pv_mps)):
        if v < -SPEED_TOLERANCE_MPS:
            raise ValueError(f"{name}={v!r} m/s: a speed below -{SPEED_TOLERANCE_MPS} m/s is "
                             "impossible for a vehicle driving forwards (small negative "
                             "speeds at standstill are measurement noise and read as 0)")



def weight_shapes(n_features: int, fc_units: int, hidden: int, lstm_layers: int, n_outputs: int,
                  head_units: int = 0) -> dict[str, tuple[int, ...]]:
    """Shapes of every array in ``weights.npz`` (torch layout, LSTM gate order i, f, g, o;
    ``lstm{i}.bias`` is torch's ``bias_ih + bias_hh``; ``head_mid`` only if head_units > 0)."""
    shapes: dict[str, tuple[int, ...]] = {
        "fc_in.weight": (fc_units, n_features),
        "fc_in.bias": (fc_units,),
    }
    for i in range(lstm_layers):
        shapes[f"lstm{i}.weight_ih"] = (4 * hidden, fc_units if i == 0 else hidden)
        shapes[f"lstm{i}.weight_hh"] = (4 * hidden, hidden)
        shapes[f"lstm{i}.bias"] = (4 * hidden,)
    if head_units:
        shapes["head_mid.weight"] = (head_units, hidden)
        shapes["head_mid.bias"] = (head_units,)
    shapes["head.weight"] = (n_outputs, head_units or hidden)
    shapes["head.bias"] = (n_outputs,)
    return shapes


def save_resources(resource_dir: str | Path, weights: dict[str, np.ndarray], meta: dict) -> Path:
    """Write ``weights.npz`` (float32) and ``meta.json`` after checking they fit together."""
    _check_meta(meta, "meta")
    args = meta["args"]
    expected = weight_shapes(len(meta["features"]), int(args["fc_units"]), int(args["hidden"]),
                             int(args["lstm_layers"]), len(meta["horizon_s"]),
                             int(args.get("head_units", 0)))
    _check_weights(weights, expected, "weights")
    out = Path(resource_dir)
    out.mkdir(parents=True, exist_ok=True)
    np.savez(out / WEIGHTS_FILE, **{k: np.asarray(weights[k], dtype=np.float32) for k in expected})
    (out / META_FILE).write_text(json.dumps(meta, indent=2) + "\n")
    return out


def write_random_resources(
    resource_dir: str | Path,
    features: list[str] | tuple[str, ...] = DEFAULT_FEATURES,
    hidden: int = 200,
    seed: int = 0,
    *,
    fc_units: int | None = None,
    lstm_layers: int = 1,
    head_units: int = 100,
    horizon_s: list[float] | tuple[float, ...] = DEFAULT_HORIZON_S,
    history: int = 81,
) -> Path:
    """Untrained resources of the right shapes (for FMU and core tests, not for use).

    Weights are uniform in ±1/sqrt(hidden) like torch's default LSTM initialisation; the
    normalisation is plausible for highway traffic so that outputs stay O(1 m/s²).
    """
    rng = np.random.default_rng(seed)
    fc_units = hidden if fc_units is None else fc_units
    features = list(features)
    shapes = weight_shapes(len(features), fc_units, hidden, lstm_layers, len(horizon_s),
                           head_units)
    bound = 1.0 / math.sqrt(hidden)
    weights = {k: rng.uniform(-bound, bound, size=s).astype(np.float32) for k, s in shapes.items()}
    typical = {  # rough (mean, std) of each feature on highway cut-ins
        "x_sv_m": (200.0, 120.0), "x_pv_m": (215.0, 120.0), "v_sv_mps": (28.0, 6.0),
        "v_pv_mps": (27.0, 6.0), "d_m": (15.0, 10.0), "v_rel_mps": (-1.0, 2.0),
        "a_sv_mps2": (-0.3, 0.8), "thw_s": (0.6, 0.4), "ttc_inv_1ps": (0.05, 0.1),
        "d_clip_m": (15.0, 10.0), "thw_inv_1ps": (1.5, 0.8), "ttc_inv_clip_1ps": (0.05, 0.1),
    }
    meta = {
        "schema": "mil.predictor/1",
        "architecture": "lstm",
        "args": {"n_features": len(features), "fc_units": fc_units, "hidden": hidden,
                 "lstm_layers": lstm_layers, "head_units": head_units, "dropout": 0.0,
                 "n_outputs": len(horizon_s)},
        "features": features,
        "norm": {"mean": [typical[f][0] for f in features],
                 "std": [typical[f][1] for f in features],
                 "target_mean": -0.3, "target_std": 0.8},
        "sample_time_s": SAMPLE_TIME_S,
        "horizon_s": [float(h) for h in horizon_s],
        "history": int(history),
        "data_hash": "random",
        "seed": int(seed),
        "metrics": {},
        "trained": False,
    }
    return save_resources(resource_dir, weights, meta)


def _check_meta(meta: object, where: str) -> None:
    if not isinstance(meta, dict):
        raise ValueError(f"{where}: expected a JSON object")
    required = ("architecture", "args", "features", "norm", "sample_time_s", "horizon_s",
                "history")
    missing = [k for k in required if k not in meta]
    if missing:
        raise ValueError(f"{where}: missing field(s) {missing}")
    if meta["architecture"] != "lstm":
        raise ValueError(f"{where}: architecture: {meta['architecture']!r} is not supported "
                         "(expected 'lstm')")
    for k in ("fc_units", "hidden", "lstm_layers"):
        if not isinstance(meta["args"].get(k), int) or meta["args"][k] < 1:
            raise ValueError(f"{where}: args.{k}: expected a positive integer")
    feats = meta["features"]
    if not isinstance(feats, list) or not feats or any(f not in FEATURE_VOCABULARY for f in feats):
        raise ValueError(f"{where}: features: {feats!r} must be a non-empty list of names from "
                         f"{list(FEATURE_VOCABULARY)}")
    norm = meta["norm"]
    for k in ("mean", "std"):
        v = norm.get(k) if isinstance(norm, dict) else None
        if not isinstance(v, list) or len(v) != len(feats):
            raise ValueError(f"{where}: norm.{k}: expected a list of {len(feats)} numbers")
    if any(not (s > 0) for s in norm["std"]):
        raise ValueError(f"{where}: norm.std: every entry must be > 0")
    for k in ("target_mean", "target_std"):
        if not isinstance(norm.get(k), (int, float)):
            raise ValueError(f"{where}: norm.{k}: expected a number")
    if not norm["target_std"] > 0:
        raise ValueError(f"{where}: norm.target_std: must be > 0")
    hz = meta["horizon_s"]
    if not isinstance(hz, list) or not hz or any(not isinstance(h, (int, float)) or h <= 0
                                                  for h in hz):
        raise ValueError(f"{where}: horizon_s: expected a non-empty list of positive seconds")


def _check_weights(weights, expected: dict[str, tuple[int, ...]], where: str) -> None:
    missing = [k for k in expected if k not in weights]
    if missing:
        raise ValueError(f"{where}: missing array(s) {missing}")
    for k, shape in expected.items():
        arr = np.asarray(weights[k])
        if arr.shape != shape:
            raise ValueError(f"{where}: {k}: shape {arr.shape}, expected {shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{where}: {k}: contains NaN or inf")


class LstmPredictor:
    """Streaming LSTM predictor: ``reset()`` at the scenario start, ``step()`` every frame.

    ``step`` returns the predicted SV acceleration [m/s²] at each ``horizon_s`` ahead.
    The big matrix products run in float32 (the weights' precision, 4× less memory traffic
    than float64: ~20 µs instead of ~65 µs for the 800 × 400 LSTM matrix here); biases,
    gates and states are float64. Parity with torch (float32) stays within 1e-5.
    """

    def __init__(self, weights: dict[str, np.ndarray], meta: dict):
        _check_meta(meta, "meta")
        self.meta = meta
        self.features: list[str] = list(meta["features"])
        self.horizon_s: list[float] = [float(h) for h in meta["horizon_s"]]
        self.sample_time_s = float(meta["sample_time_s"])
        self.history = int(meta["history"])
        args = meta["args"]
        self.hidden = n = int(args["hidden"])
        self.lstm_layers = int(args["lstm_layers"])
        self.head_units = int(args.get("head_units", 0))
        expected = weight_shapes(len(self.features), int(args["fc_units"]), self.hidden,
                                 self.lstm_layers, len(self.horizon_s), self.head_units)
        _check_weights(weights, expected, "weights")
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
        self.domain = DomainEnvelope(meta.get("domain"), len(self.features))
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
        folder = Path(resource_dir)
        wpath, mpath = folder / WEIGHTS_FILE, folder / META_FILE
        for p in (wpath, mpath):
            if not p.is_file():
                raise FileNotFoundError(f"predictor resource missing: {p}")
        try:
            meta = json.loads(mpath.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise ValueError(f"{mpath}: not valid JSON ({exc})") from None
        try:
            with np.load(wpath, allow_pickle=False) as npz:
                weights = {k: npz[k] for k in npz.files}
        except Exception as exc:  # zipfile/pickle errors differ by numpy version
            raise ValueError(f"{wpath}: not a readable .npz file ({exc})") from None
        try:
            return cls(weights, meta)
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(f"{folder}: {exc}") from None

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
        for name in RAW_INPUTS:
            value = raw.get(name)
            if value is None:
                raise ValueError(f"raw input {name!r} missing (expected {list(RAW_INPUTS)})")
            if not math.isfinite(value):
                raise ValueError(f"raw input {name!r} is not finite: {value}")
        check_speeds(raw["v_sv_mps"], raw["v_pv_mps"])
        feats = compute_features(raw, self.features)
        self.domain_weight = float(self.domain.weight(feats))
        x = (feats - self._mean) / self._std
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
            y = blend_to_persistence(y, self.domain_weight, a_now)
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
        feats = compute_features(x, self.features) if isinstance(x, dict) else \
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
        x_norm = (feats - self._mean) / self._std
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
                y = blend_to_persistence(y, self.domain.weight(feats), a_now)
        return y[0] if single else y
