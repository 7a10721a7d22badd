"""Linear MPC for adaptive cruise control (the controller FMU's core; no FMI here).

States x = [gap_m, v_rel_mps, v_mps, a_mps2] with v_rel = v_target - v_sv (positive: the
gap opens), input u = commanded acceleration. The SV's acceleration follows the command
through a first-order lag a' = (u - a) / tau (MathWorks' ACC example: G(s) = 1/(s(0.5 s+1))),
the target is assumed to keep its speed over the horizon. The model is discretised exactly
(zero-order hold, matrix exponential) at the MPC step ``ts_s``.

The QP (``controller_qp.py``) is defined sparse (states, inputs and slacks as decision
variables) and solved condensed: the states eliminated with the exact model, the slacks'
L1 penalties turned into bounds on the multipliers, a strictly convex QP in the N commands
built once per mode. It is solved exactly by a primal active-set method on its dual
(``controller_active_set.py``), warm-started from the previous solve's active set; per call
only vectors change (initial state, first command's bounds, linear cost). The native
controller runs the same algorithm in C. The MPC runs on its own grid (default 0.1 s x 30 = 3 s)
and, like a discrete controller block, executes on its own sample clock: a new QP is solved
at the first call at or after each sample instant k * sample_period_s (default 0.1 s, the
hold its prediction model assumes, as MathWorks' MPC block at Ts 0.1 s) and the command is
held in between; only the first command of each plan is applied (receding horizon). With
mil's 0.04 s communication step the solves fall at 0, 0.12, 0.2, 0.32, 0.4 ... s, on
average every 0.1 s. sample_period_s = 0 solves at every call.

Cost per horizon step k = 1..N (target present):
    w_gap (gap_k - standstill - time_gap v_k)^2 + w_v_rel v_rel_k^2
    + w_accel u_{k-1}^2 + w_jerk (u_{k-1} - u_{k-2})^2 + w_ref (a_k - a_ref_k)^2 [use_ref]
    + w_slack_safety s_k + w_slack_speed r_k
without a target the spacing terms are replaced by w_speed (v_k - v_set)^2.
Constraints: exact ZOH dynamics; a_min <= u <= a_max; |u_k - u_{k-1}| <= jerk_max ts
(first step: jerk_max * the time since the last command); soft safety gap_k + s_k >=
safe_standstill + safe_time_gap v_k and soft speed limit v_k - r_k <= v_set, s, r >= 0. The slacks carry an
L1 ("exact") penalty, so the QP stays feasible right after a cut-in while the constraint is
met exactly whenever it can be.

Limits from ISO 15622 (docs/references.md): deceleration <= 3.5 m/s^2, acceleration
<= 2 m/s^2, jerk <= 2.5 m/s^3, time gap >= 0.8 s (used as the safety time gap).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, fields, replace

import numpy as np

if __package__:  # in the source tree (fmus.controller.controller_core): from the package
    from . import controller_active_set as active_set
    from . import controller_qp as qp
else:  # flat modules inside the FMU, staged beside this one by fmus/build.py
    import controller_active_set as active_set
    import controller_qp as qp

#: ``MpcResult.status`` values (also the controller FMU's ``solver_status``).
STATUS_SOLVED = 0
STATUS_INACCURATE = 1  # iteration limit reached, hard constraints met to INACCURATE_TOL
STATUS_FAILED = 2  # no usable solution: the fallback (maximum braking) was applied

N_STATES = qp.N_STATES
discretize = qp.discretize
#: Measured speeds down to this much below 0 are standstill noise (real highD reads down to
#: about -0.09 m/s) and are used as 0; the same bound as predictor_core and plant_core.
SPEED_TOLERANCE_MPS = 0.5
#: Largest constraint violation (m, m/s, m/s^2) still accepted as an inaccurate solution.
INACCURATE_TOL = 1e-2


@dataclass
class MpcParams:
    """Tunable MPC settings (SI units)."""

    ts_s: float = 0.1  # MPC grid step [s] (MathWorks' ACC example)
    horizon_steps: int = 30  # N: 30 x 0.1 s = 3 s of prediction
    # The QP is re-solved on this sample clock, the command held in between; 0: at every
    # call. Default ts_s: the hold the prediction model assumes.
    sample_period_s: float = 0.1  # [s]
    time_gap_s: float = 1.4  # desired time gap [s] (MathWorks' ACC example)
    standstill_m: float = 10.0  # desired gap at standstill [m] (MathWorks' default spacing)
    safe_time_gap_s: float = 0.8  # soft safety constraint: ISO 15622 minimum time gap [s]
    safe_standstill_m: float = 2.0  # soft safety constraint at standstill [m]
    a_min_mps2: float = -3.5  # ISO 15622 maximum ACC deceleration [m/s^2]
    a_max_mps2: float = 2.0  # ISO 15622 maximum ACC acceleration above 20 m/s [m/s^2]
    jerk_max_mps3: float = 2.5  # ISO 15622 jerk limit [m/s^3]
    tau_s: float = 0.5  # actuator lag of the prediction model [s] (MathWorks' example)
    v_set_mps: float = 30.0  # driver's set speed [m/s] (MathWorks' example)
    w_gap: float = 0.1  # [1/m^2] spacing error
    w_v_rel: float = 1.0  # [s^2/m^2] relative speed
    w_speed: float = 0.5  # [s^2/m^2] speed error without a target
    w_accel: float = 0.5  # [s^4/m^2] command
    w_jerk: float = 5.0  # [s^4/m^2] change of command per MPC step
    w_ref: float = 10.0  # [s^4/m^2] tracking of the reference acceleration (use_ref)
    w_slack_safety: float = 100.0  # [1/m] L1 penalty of the safety slack (exact penalty)
    w_slack_speed: float = 100.0  # [s/m] L1 penalty of the set-speed slack
    # A target farther than the desired gap plus this is planned as if it were this far:
    # far targets must not pull the SV beyond its set speed, and the large spacing errors
    # would dominate (and slow down) the QP. Conservative: the plan assumes a closer target.
    max_spacing_error_m: float = 20.0  # [m]
    max_iter: int = 4000  # iteration limit of the active-set solver (a solve takes ~1-60)
    # Tolerances of the KKT check that labels a solution "solved" (classify); the solver
    # itself is exact to rounding.
    eps_abs: float = 1e-4  # absolute tolerance
    eps_rel: float = 1e-4  # relative tolerance

    def validate(self) -> None:
        """Raise ValueError naming every field that is out of range."""
        problems = []
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or isinstance(value, bool):
                problems.append(f"{f.name}={value!r} is not a number")
            elif not math.isfinite(value):
                problems.append(f"{f.name}={value!r} is not finite")
        if problems:
            raise ValueError("invalid MPC parameters: " + "; ".join(problems))
        positive = ("ts_s", "tau_s", "jerk_max_mps3", "eps_abs", "eps_rel")
        problems += [f"{n}={getattr(self, n)!r} must be > 0" for n in positive
                     if getattr(self, n) <= 0]
        non_negative = ("sample_period_s", "time_gap_s", "standstill_m", "safe_time_gap_s",
                        "safe_standstill_m", "max_spacing_error_m",
                        "v_set_mps", "w_gap", "w_v_rel", "w_speed", "w_accel", "w_jerk",
                        "w_ref", "w_slack_safety", "w_slack_speed")
        problems += [f"{n}={getattr(self, n)!r} must be >= 0" for n in non_negative
                     if getattr(self, n) < 0]
        if int(self.horizon_steps) != self.horizon_steps or not 1 <= self.horizon_steps <= 200:
            problems.append(f"horizon_steps={self.horizon_steps!r} must be an integer in 1..200")
        if int(self.max_iter) != self.max_iter or self.max_iter < 1:
            problems.append(f"max_iter={self.max_iter!r} must be a positive integer")
        if not self.w_accel + self.w_jerk > 0:
            problems.append("need w_accel > 0 or w_jerk > 0 (the QP must be strictly convex)")
        if not self.a_min_mps2 < 0 < self.a_max_mps2:
            problems.append(f"need a_min_mps2 < 0 < a_max_mps2, got {self.a_min_mps2!r}, "
                            f"{self.a_max_mps2!r}")
        if problems:
            raise ValueError("invalid MPC parameters: " + "; ".join(problems))


@dataclass
class MpcResult:
    """What one :meth:`MpcController.step` returns."""
    a_cmd_mps2: float  # command to apply now [m/s^2]
    status: int  # STATUS_SOLVED / STATUS_INACCURATE / STATUS_FAILED (of the plan in use)
    solve_time_s: float  # wall time of this call's QP solve, 0 when the command was held [s]
    fallback: bool  # True: the solver failed and maximum braking was commanded
    solved: bool = True  # False: between samples, the last command held


class MpcController:
    """Receding-horizon ACC controller; one QP per :meth:`step` at each sample instant."""

    def __init__(self, params: MpcParams | None = None):
        self.params = MpcParams() if params is None else params
        self.params.validate()
        self._build()
        self.reset()

    # -- structure, built once per mode ----------------------------------------------------
    def _build(self) -> None:
        self.n = int(self.params.horizon_steps)
        self._rows = qp.Rows(self.n)
        self.m = self._rows.m
        self._qps: dict[tuple[bool, bool], qp.Condensed] = {}
        self._qp(True, False)  # checks that the QP is strictly convex

    def _qp(self, has_target: bool, use_ref: bool) -> qp.Condensed:
        """The condensed QP of a mode (built on first use, about 10 ms)."""
        key = (has_target, use_ref)
        if key not in self._qps:
            self._qps[key] = qp.condense(self.params, has_target, use_ref)
        return self._qps[key]

    def update(self, **changes) -> None:
        """Change settings while running (a driver's set speed or time gap, say): the QP is
        rebuilt (about 10 ms per mode), the warm start and the last command are kept."""
        params = replace(self.params, **changes)
        params.validate()
        state = self.get_state()
        prepared = set(self._qps)
        self.params = params
        self._build()
        if state["y"].shape == (self.m,):
            self.set_state(state)
        else:  # new horizon: no warm start, the command and the sample clock kept
            kept = {"clock": state["clock"], "u_prev": state["u_prev"]}
            self.reset()
            self.set_state({**self.get_state(), **kept})
        for has_target, use_ref in prepared:
            self._qp(has_target, use_ref)

    def prepare(self, use_ref: bool = False) -> None:
        """Build the QPs of both target modes now, so that the first step after a cut-in
        does not pay for it; otherwise they are built on first use."""
        for has_target in (True, False):
            self._qp(has_target, use_ref)

    # -- state ------------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the warm start and the last command (start of a new run)."""
        self._cold_start()
        self._u = np.zeros(self.n)  # the last plan's commands
        self._x0 = np.zeros(N_STATES)  # the state it was planned from
        self._slack = np.zeros(self.m)  # its rows' slack b - A u
        self._u_prev = 0.0
        self._started = False  # a command exists (a first solve happened)
        self._clock_s = 0.0  # time of this call on the sample clock
        self._next_sample_s = 0.0  # next sample instant: solve at the first call at/after it
        self._solved_at_s = 0.0  # clock time of the last solve
        self._last_status = STATUS_SOLVED
        self._last_fallback = False

    def _cold_start(self) -> None:
        self._y = np.zeros(self.m)  # the rows' multipliers (warm start)
        self._free = np.zeros(self.m, dtype=bool)  # the active set's free rows (warm start)

    def get_state(self) -> dict[str, np.ndarray]:
        """Copy of everything :meth:`step` depends on besides its arguments."""
        return {
            "u": self._u.copy(), "x0": self._x0.copy(), "slack": self._slack.copy(),
            "y": self._y.copy(), "free": self._free.astype(float),
            "u_prev": np.array(self._u_prev),
            "clock": np.array([self._started, self._clock_s, self._next_sample_s,
                               self._solved_at_s, self._last_status, self._last_fallback],
                              dtype=float),
        }

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore what :meth:`get_state` returned (the horizon must match)."""
        shapes = {"u": (self.n,), "x0": (N_STATES,), "slack": (self.m,), "y": (self.m,),
                  "free": (self.m,)}
        arrays = {k: np.asarray(state[k], dtype=float) for k in shapes}
        for k, shape in shapes.items():
            if arrays[k].shape != shape:
                raise ValueError(f"MPC state {k!r} has shape {arrays[k].shape}, "
                                 f"expected {shape}")
        self._u, self._x0, self._slack = arrays["u"].copy(), arrays["x0"].copy(), \
            arrays["slack"].copy()
        self._y, self._free = arrays["y"].copy(), arrays["free"] != 0
        self._u_prev = float(state["u_prev"])
        started, clock, next_sample, solved_at, status, fallback = np.asarray(state["clock"],
                                                                              dtype=float)
        self._started = bool(started)
        self._clock_s, self._next_sample_s, self._solved_at_s = clock, next_sample, solved_at
        self._last_status, self._last_fallback = int(status), bool(fallback)

    @property
    def last_command_mps2(self) -> float:
        """The command applied last (held between samples)."""
        return self._u_prev

    # -- one control step -------------------------------------------------------------------
    def step(
        self,
        gap_m: float,
        v_rel_mps: float,
        v_mps: float,
        a_mps2: float,
        has_target: bool,
        a_ref: np.ndarray | None = None,
        dt_s: float | None = None,
    ) -> MpcResult:
        """The command to apply now: a new QP solved for the measured state at a sample
        instant (see the module docstring), else the last command held.

        ``a_ref``: reference accelerations at t + k ts, k = 1..N (e.g. the predictor's
        human-like acceleration), tracked with weight ``w_ref``; ``None``: no reference.
        ``dt_s``: time since the previous call (default: one sample period, i.e. solve);
        the time since the last solve bounds the first command's change by the jerk limit.
        """
        p = self.params
        measured = {"gap_m": gap_m, "v_rel_mps": v_rel_mps, "v_mps": v_mps, "a_mps2": a_mps2}
        bad = [f"{k}={v!r}" for k, v in measured.items() if not math.isfinite(v)]
        if bad:
            raise ValueError("MPC input not finite: " + ", ".join(bad))
        period = p.sample_period_s if p.sample_period_s > 0 else p.ts_s
        dt = period if dt_s is None else float(dt_s)
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"MPC dt_s={dt_s!r} must be a positive number")
        use_ref = a_ref is not None
        if use_ref:
            a_ref = np.asarray(a_ref, dtype=float)
            if a_ref.shape != (self.n,):
                raise ValueError(f"a_ref has shape {a_ref.shape}, expected ({self.n},)")
            if not np.all(np.isfinite(a_ref)):
                raise ValueError("a_ref contains values that are not finite")

        dt = self._tick(dt, period)
        if dt is None:  # between samples: the last command held
            return MpcResult(self._u_prev, self._last_status, 0.0, self._last_fallback,
                             solved=False)
        if has_target:
            gap_m = min(gap_m, p.standstill_m + p.time_gap_s * max(v_mps, 0.0)
                        + p.max_spacing_error_m)
        x0 = np.array([gap_m, v_rel_mps, v_mps, a_mps2], dtype=float)
        c = self._qp(bool(has_target), use_ref)
        g, b, lo, hi = self._vectors(c, x0, a_ref, dt)
        t0 = time.perf_counter()
        u_free = -_cholesky_solve(c.h_chol, g)
        sol = active_set.solve(c.a, c.k, u_free, b, c.y_ub, c.present, self._y, self._free,
                               int(p.max_iter))
        solve_time_s = time.perf_counter() - t0
        return self._apply(c, x0, g, b, sol, lo, hi, solve_time_s)

    def _tick(self, dt: float, period: float) -> float | None:
        """Advance the sample clock by ``dt``: the time since the last solve when a QP is
        due now, None between samples."""
        p = self.params
        if self._started:
            self._clock_s += dt
            # tolerance: the clock is a sum of floating-point steps
            if p.sample_period_s > 0 and self._clock_s < self._next_sample_s - 1e-9 * period:
                return None
            dt = self._clock_s - self._solved_at_s
        self._started = True
        self._solved_at_s = self._clock_s
        if p.sample_period_s > 0:  # the first sample instant after this call
            self._next_sample_s = p.sample_period_s * (
                math.floor(self._clock_s / p.sample_period_s + 1e-9) + 1)
        return dt

    def _vectors(self, c: qp.Condensed, x0: np.ndarray, a_ref: np.ndarray | None,
                 dt: float) -> tuple[np.ndarray, np.ndarray, float, float]:
        """The QP's linear cost g and right-hand sides b for this solve, and the bounds
        (lo, hi) of the first command (the jerk limit over the time since the last one)."""
        p = self.params
        g = c.g0 + c.g_x0 @ x0 + c.g_u_prev * self._u_prev
        if a_ref is not None:
            g = g + c.g_ref @ a_ref
        b = c.b0 + c.b_x0 @ x0
        du = p.jerk_max_mps3 * dt
        lo = max(p.a_min_mps2, self._u_prev - du)
        hi = min(p.a_max_mps2, self._u_prev + du)
        if lo > hi:  # previous command outside the (changed) limits: box only
            lo, hi = p.a_min_mps2, p.a_max_mps2
        b[c.rows.u_max], b[c.rows.u_min] = hi, -lo
        return g, b, lo, hi

    def _apply(self, c: qp.Condensed, x0: np.ndarray, g: np.ndarray, b: np.ndarray,
               sol: active_set.Solution, lo: float, hi: float,
               solve_time_s: float) -> MpcResult:
        """Classify the solution; the first command (or the fallback) and the warm start
        for the next solve."""
        p = self.params
        status = classify(c, g, b, sol.u, sol.y, p.eps_abs, p.eps_rel)
        if status == STATUS_FAILED:
            # fallback: maximum braking, flagged; the next solve starts cold
            self._u_prev = p.a_min_mps2
            self._cold_start()
            self._last_status, self._last_fallback = STATUS_FAILED, True
            return MpcResult(p.a_min_mps2, STATUS_FAILED, solve_time_s, True)
        u0 = float(min(max(sol.u[0], lo), hi))
        self._u, self._x0 = sol.u, x0
        self._slack = np.where(c.present, sol.slack, 0.0)  # absent rows: none
        self._y, self._free = sol.y, sol.free
        self._u_prev = u0
        self._last_status, self._last_fallback = status, False
        return MpcResult(u0, status, solve_time_s, False)

    def predicted(self) -> dict[str, np.ndarray]:
        """The last solution's trajectories over the horizon (for plots and tests)."""
        n, rows = self.n, self._rows
        c = self._qp(True, False)  # Phi and Gamma are the same in every mode
        x = (c.phi @ self._x0 + c.gamma @ self._u).reshape(n, N_STATES)
        return {
            "t_s": self.params.ts_s * np.arange(1, n + 1),
            "gap_m": x[:, 0], "v_rel_mps": x[:, 1], "v_mps": x[:, 2], "a_mps2": x[:, 3],
            "u_mps2": self._u.copy(),
            "safety_slack_m": np.maximum(-self._slack[rows.safety: rows.speed], 0.0),
        }


def _cholesky_solve(l_: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """(L L')^-1 rhs."""
    return np.linalg.solve(l_.T, np.linalg.solve(l_, rhs))


def classify(c: qp.Condensed, g: np.ndarray, b: np.ndarray, u: np.ndarray, y: np.ndarray,
             eps_abs: float, eps_rel: float) -> int:
    """Status of a solution from the QP's KKT conditions (solver-independent).

    Solved: every row's slack b - A u consistent with its multiplier (>= 0 at y = 0, <= 0
    at a soft row's full penalty, 0 in between) and stationarity Hu + g + A'y = 0, each
    within 10 (eps_abs + eps_rel scale); inaccurate: the hard rows violated by at most
    ``INACCURATE_TOL`` (usable); else failed.
    """
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
        return STATUS_FAILED
    live = c.present
    au = c.a @ u
    slack = (b - au)[live]
    yl, ub = y[live], c.y_ub[live]
    if np.any(yl < 0) or np.any(yl > ub):
        return STATUS_FAILED
    scale_p = max(float(np.max(np.abs(au[live]))), float(np.max(np.abs(b[live]))), 1.0)
    at_y = c.a.T @ y
    hu = c.h @ u
    scale_d = max(float(np.max(np.abs(hu))), float(np.max(np.abs(at_y))),
                  float(np.max(np.abs(g))), 1.0)
    tol_p = 10 * (eps_abs + eps_rel * scale_p)
    tol_d = 10 * (eps_abs + eps_rel * scale_d)
    at_zero, at_ub = yl <= 0.0, yl >= ub
    mismatch = np.where(at_zero, -slack, np.where(at_ub, slack, np.abs(slack)))
    dual = float(np.max(np.abs(hu + g + at_y)))
    if float(np.max(mismatch, initial=0.0)) <= tol_p and dual <= tol_d:
        return STATUS_SOLVED
    hard = np.isinf(ub)
    if float(np.max(-slack[hard], initial=0.0)) <= INACCURATE_TOL:
        return STATUS_INACCURATE
    return STATUS_FAILED
