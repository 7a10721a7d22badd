"""Features of the LSTM predictor and its domain check (numpy only; no ``mil`` import).

The one implementation of the features, used by training (``training/dataset.py``), the
numpy core (``predictor_core.py``), the FMU and, through generated constants, the native
predictor: the feature vocabulary and sets, the bounds of the bounded features, the
tolerance for reversed standstill speeds, and the per-feature training envelope with its
fallbacks outside it (docs/fmus.md "Domain check and fallback").
"""
from __future__ import annotations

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


#: What the core does with a frame outside the training envelope (``meta["domain"]
#: ["fallback"]``; docs/fmus.md "Domain check and fallback"); w = the domain weight:
#: ``persistence``: w · LSTM + (1 − w) · a(t) at every horizon;
#: ``zero``: w · LSTM (blend towards 0 m/s²);
#: ``decay``: w · LSTM + (1 − w) · a(t) · exp(−h / DECAY_TIME_S) (persistence fading out);
#: ``clip``: the network is fed the features clipped to the envelope (its state too), no blend;
#: ``none``: the network's prediction as it is (``in_domain`` is still reported).
FALLBACKS: tuple[str, ...] = ("persistence", "zero", "decay", "clip", "none")
DEFAULT_FALLBACK = "persistence"  # resources without a ``fallback`` entry (made before it)
#: What training writes (``fit_domain``): chosen by ``training/fallback_selection.py`` on
#: the fallback-selection set, never on a test split (docs/training.md).
CHOSEN_FALLBACK = "decay"
#: Time constant of the ``decay`` fallback, set before any comparison (not tuned): about the
#: duration of a braking or accelerating manoeuvre's onset and release.
DECAY_TIME_S = 1.0


class DomainEnvelope:
    """Per-feature range of the training data and the fallback outside it (``meta["domain"]``).

    ``meta["domain"] = {"min": [...], "max": [...], "margin": [...], "fallback": name}``, one
    entry per feature. :meth:`weight` is 1 inside [min, max] and falls linearly to 0 as the
    feature furthest outside goes ``margin`` beyond it; what happens then is the
    ``fallback`` (:data:`FALLBACKS`; default persistence). Without a ``domain`` entry
    (resources made before it existed) the weight is always 1.
    """

    def __init__(self, domain: dict | None, n_features: int):
        self.enabled = domain is not None
        self.fallback = DEFAULT_FALLBACK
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
        self.fallback = domain.get("fallback", DEFAULT_FALLBACK)
        if self.fallback not in FALLBACKS:
            raise ValueError(f"domain.fallback: {self.fallback!r} is not one of {list(FALLBACKS)}")

    def weight(self, feats: np.ndarray) -> np.ndarray:
        """Blend weight of the network in [0, 1] for features of shape (..., F)."""
        excess = np.maximum(self.lo - feats, feats - self.hi) / self.margin
        return np.clip(1.0 - np.max(np.maximum(excess, 0.0), axis=-1), 0.0, 1.0)

    def network_input(self, feats: np.ndarray) -> np.ndarray:
        """The features the network is fed: clipped to the envelope for ``clip``."""
        if self.enabled and self.fallback == "clip":
            return np.clip(feats, self.lo, self.hi)
        return feats

    def apply(self, pred: np.ndarray, weight: np.ndarray | float, a_now: np.ndarray | float,
              horizon_s: np.ndarray | list[float]) -> np.ndarray:
        """Predictions (..., H) after the fallback of frames with weight < 1."""
        if not self.enabled or self.fallback in ("clip", "none"):
            return pred
        a = np.asarray(a_now, dtype=np.float64)[..., None]
        if self.fallback == "persistence":
            target = a
        elif self.fallback == "zero":
            target = 0.0 * a
        else:  # decay
            target = a * np.exp(-np.asarray(horizon_s, dtype=np.float64) / DECAY_TIME_S)
        w = np.asarray(weight, dtype=np.float64)[..., None]
        return w * pred + (1.0 - w) * target


def fit_domain(features: np.ndarray, fallback: str = CHOSEN_FALLBACK) -> dict:
    """``meta["domain"]`` from the training frames (N, F): their range, margin half a std."""
    if fallback not in FALLBACKS:
        raise ValueError(f"fallback {fallback!r} is not one of {list(FALLBACKS)}")
    std = features.std(axis=0)
    return {"min": features.min(axis=0).tolist(), "max": features.max(axis=0).tolist(),
            "margin": np.maximum(0.5 * std, 1e-3).tolist(), "fallback": fallback}


def check_speeds(v_sv_mps: float, v_pv_mps: float) -> None:
    """Refuse only impossible speeds: below -SPEED_TOLERANCE_MPS (see there)."""
    for name, v in (("v_sv_mps", v_sv_mps), ("v_pv_mps", v_pv_mps)):
        if v < -SPEED_TOLERANCE_MPS:
            raise ValueError(f"{name}={v!r} m/s: a speed below -{SPEED_TOLERANCE_MPS} m/s is "
                             "impossible for a vehicle driving forwards (small negative "
                             "speeds at standstill are measurement noise and read as 0)")
