"""Baseline predictors of the SV's future acceleration, on the same sequences as the nets.

Each takes the recorded state at frame t only (no future information) and returns (T, H)
predictions [m/s²] for the horizon ``horizon_s``:

- ``zero``: 0 m/s² at every horizon.
- ``constant_accel`` (persistence): the current measured acceleration at every horizon.
- ``idm``: the Intelligent Driver Model (Treiber, Hennecke & Helbing 2000) with the PV as
  leader (gap ``d_m``, PV speed held constant over the horizon, the predictor cannot know
  its future), the SV's acceleration approaching the IDM's through a first-order lag
  ``tau_s``; rolled out at 0.1 s steps. Its six parameters are fitted by least squares
  over the training frames and horizons (L-BFGS through the rollout, in torch).
- ``mpc``: the project's MPC controller (``fmus.controller.controller_core``) as a
  predictor: at each frame its first control move given the recorded state (gap = d,
  v_rel, v, a; the PV is its target, as in the study's features; the previous command set
  to the recorded acceleration). Over the multi-step horizon we read the MPC's own plan
  (``MpcController.predicted()``: the SV acceleration it plans at 0.1 … 3.0 s, which
  starts with that first move through the actuator lag), linearly interpolated to
  ``horizon_s``; if the solver fell back, its command is held through the lag τ:
  a(t+h) = a_cmd + (a_t − a_cmd)·exp(−h/τ).
"""
from __future__ import annotations

import math

import numpy as np
import torch

from fmus.predictor.predictor_core import SAMPLE_TIME_S
from training.dataset import EventSequence

IDM_INIT = {"v0_mps": 33.0, "time_gap_s": 1.2, "s0_m": 2.0, "a_max_mps2": 1.5,
            "b_comf_mps2": 2.0, "tau_s": 0.5}  # Treiber's highway values; tau: actuator lag
IDM_DELTA = 4.0  # acceleration exponent (Treiber et al. 2000)
_GAP_FLOOR_M = 0.5  # the PV may still overlap the SV laterally before the cut-in


def zero_predict(seqs: list[EventSequence], horizon_s: list[float]) -> list[np.ndarray]:
    return [np.zeros((s.length, len(horizon_s))) for s in seqs]


def constant_accel_predict(seqs: list[EventSequence], horizon_s: list[float]
                           ) -> list[np.ndarray]:
    return [np.repeat(s.raw["a_sv_mps2"][:, None], len(horizon_s), axis=1) for s in seqs]


def _stack_states(seqs: list[EventSequence]) -> dict[str, np.ndarray]:
    return {k: np.concatenate([s.raw[k] for s in seqs]) for k in
            ("v_sv_mps", "v_pv_mps", "d_m", "a_sv_mps2")}


ROLLOUT_STEP_S = 0.1  # IDM integration step (the MPC's grid; 2.5 frames)


def _idm_rollout(p: dict, state: dict, horizon_s: list[float], dt_s: float, lib):
    """Roll the IDM + lag forward at ``dt_s``; returns (n_frames, H), horizons between
    integration points linearly interpolated. ``lib`` is numpy or torch (for the fit)."""
    def clamp(x, lo=None, hi=None):
        return np.clip(x, lo, hi) if lib is np else torch.clamp(x, min=lo, max=hi)

    v, v_pv, d, a = state["v_sv_mps"], state["v_pv_mps"], state["d_m"], state["a_sv_mps2"]
    n_steps = int(math.ceil(round(max(horizon_s) / dt_s, 9)))
    # Exact discretisation of the first-order lag over one step.
    alpha = 1.0 - (torch.exp(-dt_s / p["tau_s"]) if lib is torch else math.exp(-dt_s / p["tau_s"]))
    sqrt_ab = (p["a_max_mps2"] * p["b_comf_mps2"]) ** 0.5
    traj = [a]
    for _ in range(n_steps):
        gap = clamp(d, _GAP_FLOOR_M)
        s_star = clamp(p["s0_m"] + v * p["time_gap_s"] + v * (v - v_pv) / (2.0 * sqrt_ab), 0.0)
        a_idm = p["a_max_mps2"] * (1.0 - (clamp(v, 0.0) / p["v0_mps"]) ** IDM_DELTA
                                   - (s_star / gap) ** 2)
        a = a + (clamp(a_idm, -9.0, 9.0) - a) * alpha
        v_new = v + a * dt_s
        d = d + (v_pv - 0.5 * (v + v_new)) * dt_s
        v = v_new
        traj.append(a)
    traj = torch.stack(traj, -1) if lib is torch else np.stack(traj, -1)  # (n, steps + 1)
    out = []
    for h in horizon_s:
        pos = round(h / dt_s, 9)
        lo = min(int(math.floor(pos)), n_steps)
        frac = pos - lo
        hi = min(lo + 1, n_steps)
        out.append((1 - frac) * traj[:, lo] + frac * traj[:, hi])
    return torch.stack(out, -1) if lib is torch else np.stack(out, -1)


def fit_idm(train: list[EventSequence], horizon_s: list[float], dt_s: float = ROLLOUT_STEP_S,
            iterations: int = 40, max_frames: int = 6000) -> dict:
    """Least-squares IDM parameters over training frames × horizons (masked), L-BFGS on
    log-parameters. Consecutive frames are nearly duplicates, so an evenly strided subset
    of at most ``max_frames`` frames is used."""
    state = _stack_states(train)
    targets = np.concatenate([s.targets for s in train])
    mask = np.concatenate([s.mask for s in train])
    stride = max(1, int(math.ceil(targets.shape[0] / max_frames)))
    state = {k: v[::stride] for k, v in state.items()}
    targets, mask = targets[::stride], mask[::stride]
    st = {k: torch.tensor(v, dtype=torch.float64) for k, v in state.items()}
    tgt = torch.tensor(targets, dtype=torch.float64)
    msk = torch.tensor(mask)
    logp = {k: torch.tensor(math.log(v), dtype=torch.float64, requires_grad=True)
            for k, v in IDM_INIT.items()}
    opt = torch.optim.LBFGS(list(logp.values()), lr=1.0, max_iter=iterations,
                            line_search_fn="strong_wolfe")

    def closure():
        opt.zero_grad()
        p = {k: torch.exp(v) for k, v in logp.items()}
        loss = ((_idm_rollout(p, st, horizon_s, dt_s, torch) - tgt)[msk] ** 2).mean()
        loss.backward()
        return loss

    opt.step(closure)
    with torch.no_grad():
        p = {k: torch.exp(v) for k, v in logp.items()}
        loss = ((_idm_rollout(p, st, horizon_s, dt_s, torch) - tgt)[msk] ** 2).mean()
    params = {k: float(torch.exp(v.detach())) for k, v in logp.items()}
    params["train_rmse_mps2"] = float(loss.detach()) ** 0.5
    params["rollout_step_s"] = dt_s
    return params


def idm_predict(seqs: list[EventSequence], horizon_s: list[float], params: dict,
                dt_s: float = ROLLOUT_STEP_S) -> list[np.ndarray]:
    out = _idm_rollout(params, _stack_states(seqs), horizon_s, dt_s, np)
    return np.split(out, np.cumsum([s.length for s in seqs])[:-1])


def mpc_available() -> str | None:
    """None if the controller core imports, else the reason it does not."""
    try:
        from fmus.controller.controller_core import MpcController, MpcParams  # noqa: F401
    except Exception as exc:  # not there yet, or casadi missing
        return f"{type(exc).__name__}: {exc}"
    return None


def mpc_predict(seqs: list[EventSequence], horizon_s: list[float], progress: bool = False
                ) -> list[np.ndarray]:
    from fmus.controller.controller_core import MpcController, MpcParams

    params = MpcParams(sample_period_s=0.0)  # a plan at every frame, not on a 0.1 s clock
    tau_s = float(params.tau_s)
    ctrl = MpcController(params)
    h = np.asarray(horizon_s)
    lag = np.exp(-h / tau_s)
    out = []
    iterator = seqs
    if progress:
        from tqdm import tqdm

        iterator = tqdm(seqs, desc="mpc baseline", unit="event", leave=False)
    for s in iterator:
        ctrl.reset()  # each event from a cold start, like a scenario
        pred = np.empty((s.length, len(h)))
        r = s.raw
        for t in range(s.length):
            a_t = float(r["a_sv_mps2"][t])
            # "Given the recorded state": the last command is the recorded acceleration,
            # so the jerk limit acts from where the human driver actually is.
            state = ctrl.get_state()
            state["u_prev"] = np.array(a_t)
            ctrl.set_state(state)
            res = ctrl.step(gap_m=float(r["d_m"][t]),
                            v_rel_mps=float(r["v_pv_mps"][t] - r["v_sv_mps"][t]),
                            v_mps=float(r["v_sv_mps"][t]), a_mps2=a_t, has_target=True,
                            a_ref=None, dt_s=SAMPLE_TIME_S)
            if res.fallback:  # no plan: hold the (fallback) command through the lag
                a_cmd = float(res.a_cmd_mps2)
                pred[t] = a_cmd + (a_t - a_cmd) * lag
            else:
                plan = ctrl.predicted()
                pred[t] = np.interp(h, np.r_[0.0, plan["t_s"]], np.r_[a_t, plan["a_mps2"]])
        out.append(pred)
    return out
