"""Training loop: Adam, half-MSE, early stopping on validation loss, best-checkpoint restore.

Both networks are trained sequence-to-sequence on whole event sequences: the LSTM starts
each sequence from a zero state and sees it frame by frame, exactly as the streaming core
in the FMU does from the scenario start (so there is no window/stream mismatch). To keep
it from learning a clock (every event window starts 40 frames before the lane change),
each training sequence starts at a random offset every epoch (``crop_frames``).
"""
from __future__ import annotations

import copy
import math
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from fmus.predictor.predictor_core import DomainEnvelope, fit_domain
from mil.errors import InputError
from training.dataset import (
    Dataset,
    EventSequence,
    Split,
    fit_norm,
    is_cutin,
    target_scale,
    to_arrays,
)
from training.models import build_model

CHECKPOINT_FORMAT = "mil.checkpoint/1"


@dataclass
class TrainConfig:
    """Hyper-parameters; the study's: Adam, lr 1e-4, half-MSE, patience 5."""

    model: str = "lstm"  # lstm | ann
    lr: float = 1e-4
    batch_size: int = 16
    max_epochs: int = 300
    patience: int = 5  # epochs without validation improvement before stopping
    min_delta: float = 0.0  # an improvement must beat the best by more than this
    seed: int = 0
    device: str = "auto"  # auto | cpu | cuda
    threads: int = 2
    crop_frames: int | None = None  # max random start offset; None: a third of the sequence
    weight_decay: float = 0.0
    max_minutes: float | None = None  # wall-clock cap (recorded as stop reason)
    residual: bool = True  # predict the change from the current acceleration (see docs)
    per_horizon_norm: bool = True  # normalise the targets per horizon (see docs)
    #: Loss weight of a cut-in sequence relative to a car-following one (1: all equal);
    #: applied to the training loss and to the validation loss that early stopping selects on.
    cutin_weight: float = 1.0
    model_args: dict = field(default_factory=dict)
    #: Sizes of the LSTM (fc_units, hidden, head_units), applied only when model == "lstm",
    #: so that one config can train both nets (``mil evaluate``).
    lstm_args: dict = field(default_factory=dict)


@dataclass
class TrainResult:
    """A trained model with its checkpoint, loss history and why training stopped."""
    model: torch.nn.Module
    checkpoint: dict
    history: list[dict]
    best_epoch: int
    stop_reason: str
    seconds: float


def pick_device(name: str) -> torch.device:
    """The torch device for ``auto``/``cpu``/``cuda`` (InputError when CUDA is asked for but absent)."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise InputError("CUDA is not available on this machine", field="--device")
    if name not in ("cpu", "cuda"):
        raise InputError(f"unknown device {name!r} (expected auto, cpu or cuda)",
                         field="--device")
    return torch.device(name)


def half_mse(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor,
             weight: torch.Tensor | None = None) -> torch.Tensor:
    """Matlab's regressionLayer loss: ½ · mean squared error over the valid entries.

    ``weight`` (one per sequence, optional) makes it the weighted mean over the valid
    entries; ``None`` (or all weights equal) is the plain mean."""
    if weight is None:
        diff = (pred - target)[mask]
        return 0.5 * (diff * diff).mean()
    w = mask * weight.reshape(-1, *([1] * (mask.dim() - 1)))
    return 0.5 * (w * (pred - target) ** 2).sum() / w.sum()


def sequence_weights(seqs: list[EventSequence], cutin_weight: float) -> np.ndarray | None:
    """Per-sequence loss weights (None when every sequence weighs the same)."""
    if cutin_weight == 1.0:
        return None
    return np.array([cutin_weight if is_cutin(s) else 1.0 for s in seqs], dtype=np.float32)


def _cropped_batch(x, y, m, lengths, idx, crop_max, rng):
    """Batch of sequences each started at a random offset (shifted to the front)."""
    xs, ys, ms = np.zeros_like(x[idx]), np.zeros_like(y[idx]), np.zeros_like(m[idx])
    for j, i in enumerate(idx):
        off = int(rng.integers(0, crop_max + 1)) if crop_max > 0 else 0
        n = lengths[i] - off
        xs[j, :n], ys[j, :n], ms[j, :n] = x[i, off:lengths[i]], y[i, off:lengths[i]], \
            m[i, off:lengths[i]]
        xs[j, n:] = xs[j, n - 1]
    t_used = int(max(lengths[i] for i in idx))
    return xs[:, :t_used], ys[:, :t_used], ms[:, :t_used]


def _evaluate_loss(model, x, y, m, device, w: np.ndarray | None = None) -> float:
    model.eval()
    with torch.no_grad():
        pred = model(torch.from_numpy(x).to(device))
        return float(half_mse(pred, torch.from_numpy(y).to(device),
                              torch.from_numpy(m).to(device),
                              None if w is None else torch.from_numpy(w).to(device)))


class _StopProgress:
    """Progress bar towards early stopping, not towards ``max_epochs``.

    It fills with the epochs since the last validation improvement and empties when the
    validation loss improves, so a full bar is where training stops; the epoch count, the
    losses and the best epoch are shown beside it. No ETA: the end is not known in advance.
    """

    def __init__(self, config: TrainConfig, enabled: bool):
        self.config, self.bar = config, None
        if enabled:
            self.bar = tqdm(total=config.patience, leave=False,
                            desc=f"train {config.model} seed {config.seed}",
                            bar_format="{desc}: {bar} {n}/{total} epochs without validation "
                                       "improvement{postfix}")

    def update(self, epoch: int, bad_epochs: int, entry: dict, best_epoch: int) -> None:
        if self.bar is None:
            return
        self.bar.n = bad_epochs
        self.bar.set_postfix(ordered_dict={"epoch": f"{epoch}/{self.config.max_epochs}",
                                           "train": f"{entry['train_rmse_mps2']:.3f}",
                                           "val": f"{entry['val_rmse_mps2']:.3f}",
                                           "best": best_epoch})

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


@dataclass
class _Data:
    """Normalised training and validation arrays (sequence, frame, feature/horizon)."""

    x_tr: np.ndarray
    y_tr: np.ndarray
    m_tr: np.ndarray
    x_va: np.ndarray
    y_va: np.ndarray
    m_va: np.ndarray
    lengths: np.ndarray
    crop_max: int
    t_std: float
    w_tr: np.ndarray | None = None  # per-sequence loss weights (None: all equal)
    w_va: np.ndarray | None = None


def _check_config(config: TrainConfig) -> None:
    if config.model not in ("lstm", "ann"):
        raise InputError(f"unknown model {config.model!r} (expected lstm or ann)",
                         field="--model")
    if not config.lr > 0:
        raise InputError(f"learning rate must be > 0, got {config.lr}", field="--lr")
    if not (config.cutin_weight > 0 and math.isfinite(config.cutin_weight)):
        raise InputError(f"cut-in weight must be a finite number > 0, got "
                         f"{config.cutin_weight}", field="--cutin-weight")


def _epoch(model, opt, data: _Data, config: TrainConfig, rng, device) -> float:
    """One pass over the training sequences in random order, each randomly cropped; the
    epoch's training loss: the mean of its mini-batch losses weighted by their valid
    entries (what Matlab's training plot shows; a second pass over the whole training set
    in eval mode only for this curve cost 28-33 % of each epoch)."""
    model.train()
    order = rng.permutation(len(data.lengths))
    total, count = 0.0, 0
    for start in range(0, len(order), config.batch_size):
        idx = order[start:start + config.batch_size]
        xb, yb, mb = _cropped_batch(data.x_tr, data.y_tr, data.m_tr, data.lengths, idx,
                                    data.crop_max, rng)
        if not mb.any():
            continue
        wb = None if data.w_tr is None else torch.from_numpy(data.w_tr[idx]).to(device)
        loss = half_mse(model(torch.from_numpy(xb).to(device)),
                        torch.from_numpy(yb).to(device), torch.from_numpy(mb).to(device), wb)
        opt.zero_grad()
        loss.backward()
        opt.step()
        n = int(mb.sum())
        total, count = total + float(loss.detach()) * n, count + n
    return total / count if count else math.nan


def _fit(model, data: _Data, config: TrainConfig, rng, device, progress: bool):
    """Epochs until early stopping (or the epoch/time limit); the best-validation weights.

    Returns (history, best_val, best_epoch, best_state, stop_reason, seconds)."""
    opt = torch.optim.Adam(model.parameters(), lr=config.lr, weight_decay=config.weight_decay)
    history: list[dict] = []
    best_val, best_epoch, best_state, bad_epochs = math.inf, 0, None, 0
    stop_reason = "max_epochs"
    t0 = time.perf_counter()
    bar = _StopProgress(config, progress)
    try:
        for epoch in range(1, config.max_epochs + 1):
            train_loss = _epoch(model, opt, data, config, rng, device)
            val_loss = _evaluate_loss(model, data.x_va, data.y_va, data.m_va, device, data.w_va)
            if not (math.isfinite(train_loss) and math.isfinite(val_loss)):
                stop_reason = "diverged (non-finite loss)"
                break
            # RMSE in m/s² (the study's Fig. 3 curves): sqrt(2 · half-MSE) · target std.
            history.append({"epoch": epoch, "train_loss": train_loss, "val_loss": val_loss,
                            "train_rmse_mps2": math.sqrt(2 * train_loss) * data.t_std,
                            "val_rmse_mps2": math.sqrt(2 * val_loss) * data.t_std,
                            "seconds": time.perf_counter() - t0})
            if val_loss < best_val - config.min_delta:
                best_val, best_epoch, bad_epochs = val_loss, epoch, 0
                best_state = copy.deepcopy(model.state_dict())
            else:
                bad_epochs += 1
            bar.update(epoch, bad_epochs, history[-1], best_epoch)
            if bad_epochs >= config.patience:
                stop_reason = f"early stopping (no validation improvement in {config.patience} epochs)"
                break
            if config.max_minutes and time.perf_counter() - t0 > 60 * config.max_minutes:
                stop_reason = f"time limit ({config.max_minutes} min)"
                break
    finally:
        bar.close()
    return history, best_val, best_epoch, best_state, stop_reason, time.perf_counter() - t0


def train_model(dataset: Dataset, split: Split, config: TrainConfig,
                progress: bool = True) -> TrainResult:
    """Train one model with one seed; returns the best-validation model and checkpoint."""
    _check_config(config)
    torch.set_num_threads(max(1, config.threads))
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    device = pick_device(config.device)

    train_seqs: list[EventSequence] = dataset.subset(split.train)
    val_seqs = dataset.subset(split.val)
    norm = fit_norm(train_seqs, residual=config.residual,
                    per_horizon=config.per_horizon_norm)
    x_tr, y_tr, m_tr = to_arrays(train_seqs, norm)
    x_va, y_va, m_va = to_arrays(val_seqs, norm)
    lengths = np.array([s.length for s in train_seqs])
    crop_max = int(min(lengths) // 3) if config.crop_frames is None else int(config.crop_frames)
    crop_max = max(0, min(crop_max, int(min(lengths)) - 1))
    # RMSE in m/s² from the normalised loss (per-horizon scales: their rms)
    t_std = float(np.sqrt(np.mean(np.square(target_scale(norm)[1]))))
    data = _Data(x_tr, y_tr, m_tr, x_va, y_va, m_va, lengths, crop_max, t_std,
                 sequence_weights(train_seqs, config.cutin_weight),
                 sequence_weights(val_seqs, config.cutin_weight))

    n_f, n_h = x_tr.shape[2], y_tr.shape[2]
    model = build_model(config.model, {"n_features": n_f, "n_outputs": n_h,
                                       **config.model_args,
                                       **(config.lstm_args if config.model == "lstm" else {})}
                        ).to(device)
    # Losses of the untrained model: the reference "the loss falls" is judged against.
    initial = {"train_loss": _evaluate_loss(model, x_tr, y_tr, m_tr, device, data.w_tr),
               "val_loss": _evaluate_loss(model, x_va, y_va, m_va, device, data.w_va)}
    history, best_val, best_epoch, best_state, stop_reason, seconds = _fit(
        model, data, config, rng, device, progress)
    if best_state is not None:
        model.load_state_dict(best_state)  # best-checkpoint restore
    model.eval()
    t_std = data.t_std
    ckpt = {
        "format": CHECKPOINT_FORMAT,
        "architecture": config.model,
        "args": dict(model.args),
        "state_dict": {k: v.detach().cpu() for k, v in model.state_dict().items()},
        "features": list(dataset.feature_names),
        "norm": norm,
        "domain": fit_domain(np.concatenate([s.features for s in train_seqs])),
        "horizon_s": list(dataset.horizon_s),
        "sample_time_s": dataset.sample_time_s,
        "history": int(max(lengths)),
        "data_hash": dataset.data_hash,
        "seed": config.seed,
        "split": {k: v for k, v in split.as_dict().items() if k != "test_events"},
        "config": {k: v for k, v in asdict(config).items()},
        "train_history": history,
        "metrics": {"best_epoch": best_epoch,
                    "best_val_rmse_mps2": (math.sqrt(2 * best_val) * t_std
                                           if math.isfinite(best_val) else None),
                    "epochs": len(history), "stop_reason": stop_reason,
                    "initial_train_loss": initial["train_loss"],
                    "initial_val_loss": initial["val_loss"],
                    "train_seconds": seconds, "device": str(device)},
    }
    return TrainResult(model=model, checkpoint=ckpt, history=history, best_epoch=best_epoch,
                       stop_reason=stop_reason, seconds=seconds)


def save_checkpoint(ckpt: dict, path: str | Path) -> Path:
    """Write a checkpoint (torch.save) to ``path``, creating its folder."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    torch.save(ckpt, tmp)
    tmp.replace(path)  # never leave a half-written checkpoint
    return path


REQUIRED_CKPT_KEYS = ("format", "architecture", "args", "state_dict", "features", "norm",
                      "horizon_s", "sample_time_s", "history", "data_hash", "seed")


def load_checkpoint(path: str | Path) -> tuple[torch.nn.Module, dict]:
    """Rebuild the model of a checkpoint; InputError for missing/corrupt/incomplete files."""
    path = Path(path)
    if not path.is_file():
        raise InputError("checkpoint not found (train one with `mil train`)", file=str(path))
    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for a corrupt file
        raise InputError(f"not a readable checkpoint ({type(exc).__name__}: {exc})",
                         file=str(path)) from None
    if not isinstance(ckpt, dict) or ckpt.get("format") != CHECKPOINT_FORMAT:
        raise InputError(f"not a mil checkpoint (expected format {CHECKPOINT_FORMAT!r})",
                         file=str(path))
    missing = [k for k in REQUIRED_CKPT_KEYS if k not in ckpt]
    if missing:
        raise InputError(f"checkpoint lacks {missing}", file=str(path))
    try:
        model = build_model(ckpt["architecture"], ckpt["args"])
        model.load_state_dict(ckpt["state_dict"])
    except (KeyError, TypeError, RuntimeError) as exc:
        raise InputError(f"checkpoint does not match its architecture ({exc})",
                         file=str(path)) from None
    model.eval()
    return model, ckpt


def check_compatible(ckpt: dict, dataset: Dataset, where: str) -> None:
    """The checkpoint's features and horizon must match the data it is applied to."""
    if list(ckpt["features"]) != list(dataset.feature_names):
        raise InputError(f"feature set mismatch: checkpoint has {ckpt['features']}, data is "
                         f"prepared with {dataset.feature_names} (use --features "
                         f"{','.join(ckpt['features'])})", file=where, field="features")
    if [round(h, 6) for h in ckpt["horizon_s"]] != [round(h, 6) for h in dataset.horizon_s]:
        raise InputError("horizon mismatch between checkpoint and data", file=where,
                         field="horizon_s")


def predict(model: torch.nn.Module, ckpt: dict, seqs: list[EventSequence],
            device: str | torch.device = "cpu") -> list[np.ndarray]:
    """Predictions [m/s²] (T, H) for whole sequences from a zero state (streaming order),
    with the LSTM's out-of-domain fallback as the predictor core applies it."""
    norm = ckpt["norm"]
    env = None
    if ckpt["architecture"] == "lstm" and ckpt.get("domain") is not None:
        env = DomainEnvelope(ckpt["domain"], len(ckpt["features"]))
    net_seqs = seqs if env is None else \
        [replace(s, features=env.network_input(s.features)) for s in seqs]
    x, _, _ = to_arrays(net_seqs, norm)
    model = model.to(device).eval()
    with torch.no_grad():
        out = model(torch.from_numpy(x).to(device)).cpu().numpy().astype(np.float64)
    t_mean, t_std = target_scale(norm)
    out = out * t_std + t_mean
    preds = [out[i, :s.length] + (s.raw["a_sv_mps2"][:, None] if norm.get("residual") else 0.0)
             for i, s in enumerate(seqs)]
    if env is not None:  # the shipped predictor's fallback outside the training envelope
        preds = [env.apply(p, env.weight(s.features), s.raw["a_sv_mps2"], ckpt["horizon_s"])
                 for p, s in zip(preds, seqs, strict=True)]
    return preds
