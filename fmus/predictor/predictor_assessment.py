"""Self-assessment of the predictor: per horizon, the net's recent realised errors against
persistence's, and the two combined by them (docs/fmus.md "Self-assessment").

The predictor learns the true acceleration one frame later (it is an input), so for each
horizon h it knows, ceil(h / dt) frames after a prediction, how wrong that prediction was,
and how wrong persistence a(t + h) = a(t) was. :class:`SelfAssessment` keeps, per horizon,
the exponentially weighted sums (time constant ``tau_s``) of the net's squared errors
S_nn, persistence's S_pp and their product S_np, and publishes the weight of the
least-squares combination of the two, shrunk towards a prior weight w0:

    w_h = clip((S_pp - S_np + F_h w0) / (S_nn + S_pp - 2 S_np + F_h), 0, 1),
    combined = w_h net + (1 - w_h) a(t),

which minimises  w² S_nn + (1 - w)² S_pp + 2 w (1 - w) S_np + F_h (w - w0)²: the recent
squared error of the combination plus a penalty for leaving w0. With F_h = 0 these are the
optimal combination weights of Bates & Granger (1969), which use the errors' correlation:
the net's and persistence's errors move together (both miss what nobody saw coming), so
inverse-MSE weights, which ignore that, keep giving persistence a share where the net is
plainly better. F_h = (floor_mps2 · h / 1 s)² is the evidence floor: errors far below it
(calm driving, where both are right) barely move w from w0, errors well above it decide.
Before the first realised error at h (the warm-up, the first ceil(h / dt) frames) the
sums are 0 and w_h = w0. The sums are not normalised: a stream's first errors count
against F_h with their small weight (1 - exp(-dt / tau)), so evidence builds up over
seconds rather than from one frame.

The truth of a prediction made at frame m for m·dt + h lies between frames (linear
interpolation, as the training targets: training/dataset.py ``future_values``); it is
known at frame n = m + ceil(h / dt) from a(n) and a(n − 1). One implementation: the FMU
streams :meth:`SelfAssessment.step`, training/evaluate.py calls :func:`combine_sequence`,
which loops over the same step; the native FMU (fmus/native/predictor/model.c) is its
C twin with the constants :func:`native_constants` gives it.

Nothing here imports ``mil``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Forgetting time constant of the error sums [s]. TAU_S, PRIOR_WEIGHT and FLOOR_MPS2 were
#: chosen together by training/assessment_tuning.py on the validation split and its
#: perturbations (docs/training.md "Self-assessment"), never on a test condition.
TAU_S = 16.0
#: w0: the net's weight before any evidence, and where calm driving leaves it.
PRIOR_WEIGHT = 0.8
#: Evidence floor: an RMSE [m/s²] at 1 s (proportional to h) below which errors barely
#: move the weights.
FLOOR_MPS2 = 0.3
#: Where the settings come from in meta.json (optional; the defaults above otherwise).
META_KEY = "self_assessment"


@dataclass(frozen=True)
class Settings:
    """The combination's settings (``meta["self_assessment"]``; the defaults above)."""

    tau_s: float = TAU_S
    prior_weight: float = PRIOR_WEIGHT
    floor_mps2: float = FLOOR_MPS2

    @classmethod
    def from_meta(cls, meta: dict | None) -> Settings:
        """From ``meta["self_assessment"]`` (each key optional); ValueError if bad."""
        cfg = (meta or {}).get(META_KEY) or {}
        if not isinstance(cfg, dict):
            raise ValueError(f"{META_KEY}: expected an object with {list(SETTING_KEYS)}")
        out = cls(**{k: float(cfg.get(k, getattr(cls, k))) for k in SETTING_KEYS})
        for k in SETTING_KEYS:
            v = getattr(out, k)
            if k == "prior_weight":
                if not 0.0 <= v <= 1.0:
                    raise ValueError(f"{META_KEY}.{k}: must lie in [0, 1], got {v!r}")
            elif not (v > 0 and math.isfinite(v)):
                raise ValueError(f"{META_KEY}.{k}: must be a positive number, got {v!r}")
        return out


SETTING_KEYS = ("tau_s", "prior_weight", "floor_mps2")


def horizon_lags(horizon_s, sample_time_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(lag, frac) per horizon: the error of a prediction for h is known ``lag`` =
    ceil(h / dt) frames later; its truth is (1 − frac) a(n) + frac a(n − 1)."""
    q = np.array([round(float(h) / sample_time_s, 9) for h in horizon_s])
    lag = np.ceil(q).astype(np.int64)
    if np.any(lag < 1):
        raise ValueError("self-assessment: every horizon must be > 0")
    return lag, lag - q


class SelfAssessment:
    """Streaming per-horizon combination of the net with persistence (see the module)."""

    def __init__(self, horizon_s, sample_time_s: float, settings: Settings = Settings()):
        self.lag, self.frac = horizon_lags(horizon_s, sample_time_s)
        self.n_h = len(self.lag)
        self.depth = int(self.lag.max())
        self.settings = settings
        self.decay = math.exp(-sample_time_s / settings.tau_s)
        self.prior = settings.prior_weight
        self.floor = (settings.floor_mps2 * np.asarray(horizon_s, dtype=np.float64)) ** 2
        self._cols = np.arange(self.n_h)
        self.reset()

    def reset(self) -> None:
        """Forget every error: the warm-up starts again."""
        self.net_hist = np.zeros((self.depth, self.n_h))  # net's predictions, frame % depth
        self.a_hist = np.zeros(self.depth + 1)  # a(t), frame % (depth + 1)
        # weighted sums of the errors' products: net², persistence², net · persistence
        self.sse = np.zeros((3, self.n_h))
        self.sw = np.zeros(self.n_h)  # weighted count of realised errors
        self.frames = 0
        self.weight = np.full(self.n_h, self.prior)

    def step(self, a_now: float, net: np.ndarray) -> np.ndarray:
        """Learn the errors that frame ``frames`` realises, then combine ``net`` (H,)."""
        n = self.frames
        a_now = float(a_now)
        known = self.lag <= n
        if known.any():
            a_prev = self.a_hist[(n - 1) % (self.depth + 1)]
            truth = (1.0 - self.frac) * a_now + self.frac * a_prev
            made = n - self.lag
            e_net = self.net_hist[made % self.depth, self._cols] - truth
            e_per = self.a_hist[made % (self.depth + 1)] - truth
            lam = np.where(known, self.decay, 1.0)
            gain = np.where(known, 1.0 - self.decay, 0.0)
            self.sse[0] = lam * self.sse[0] + gain * e_net * e_net
            self.sse[1] = lam * self.sse[1] + gain * e_per * e_per
            self.sse[2] = lam * self.sse[2] + gain * e_net * e_per
            self.sw = lam * self.sw + gain
        s_nn, s_pp, s_np = self.sse
        num = (s_pp - s_np) + self.floor * self.prior
        den = (s_nn + s_pp - 2.0 * s_np) + self.floor  # E[(e_net - e_per)²] + F > 0
        self.weight = np.minimum(np.maximum(num / den, 0.0), 1.0)
        net = np.asarray(net, dtype=np.float64)
        self.net_hist[n % self.depth] = net
        self.a_hist[n % (self.depth + 1)] = a_now
        self.frames = n + 1
        return self.weight * net + (1.0 - self.weight) * a_now

    def recent_rmse(self) -> tuple[np.ndarray, np.ndarray]:
        """(net, persistence) RMSE per horizon over the recent window [m/s²]; 0 before the
        first realised error."""
        sw = np.where(self.sw > 0, self.sw, 1.0)
        return np.sqrt(self.sse[0] / sw), np.sqrt(self.sse[1] / sw)

    def warmed_up(self) -> np.ndarray:
        """Per horizon: whether at least one realised error is known."""
        return self.lag < self.frames

    # -- FMU state ---------------------------------------------------------------------
    def get_state(self) -> dict[str, np.ndarray]:
        return {"net_hist": self.net_hist.copy(), "a_hist": self.a_hist.copy(),
                "sse": self.sse.copy(), "sw": self.sw.copy(), "frames": np.array(self.frames),
                "weight": self.weight.copy()}

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        shapes = {"net_hist": self.net_hist.shape, "a_hist": self.a_hist.shape,
                  "sse": self.sse.shape, "sw": self.sw.shape, "weight": self.weight.shape}
        arrays = {k: np.array(state[k], dtype=np.float64) for k in shapes}
        for k, shape in shapes.items():
            if arrays[k].shape != shape:
                raise ValueError(f"state: {k} must have shape {shape}, got {arrays[k].shape}")
        self.net_hist, self.a_hist = arrays["net_hist"], arrays["a_hist"]
        self.sse, self.sw, self.weight = arrays["sse"], arrays["sw"], arrays["weight"]
        self.frames = int(state["frames"])


def combine_sequence(a: np.ndarray, net: np.ndarray, horizon_s, sample_time_s: float,
                     settings: Settings = Settings()) -> tuple[np.ndarray, np.ndarray]:
    """(combined (T, H), net weight (T, H)) of one sequence streamed from a fresh state:
    what the FMU outputs for the same frames."""
    sa = SelfAssessment(horizon_s, sample_time_s, settings)
    out, weight = np.empty_like(net, dtype=np.float64), np.empty_like(net, dtype=np.float64)
    for t in range(net.shape[0]):
        out[t] = sa.step(a[t], net[t])
        weight[t] = sa.weight
    return out, weight


def warmup_mask(n_frames: int, horizon_s, sample_time_s: float) -> np.ndarray:
    """(T, H) True from the first frame at which an error at h is known (after warm-up)."""
    lag, _ = horizon_lags(horizon_s, sample_time_s)
    return np.arange(n_frames)[:, None] > lag[None, :] - 1


def native_constants(sa: SelfAssessment) -> dict:
    """What the C twin needs: lags, fractions, floors, the per-frame decay, the prior."""
    return {"lag": [int(x) for x in sa.lag], "frac": [float(x) for x in sa.frac],
            "floor": [float(x) for x in sa.floor], "depth": sa.depth, "decay": sa.decay,
            "prior": sa.prior}
