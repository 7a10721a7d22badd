"""Linear MPC for adaptive cruise control (the controller FMU's core; no FMI here).

States x = [gap_m, v_rel_mps, v_mps, a_mps2] with v_rel = v_target - v_sv (positive: the
gap opens), input u = commanded acceleration. The SV's acceleration follows the command
through a first-order lag a' = (u - a) / tau (MathWorks' ACC example: G(s) = 1/(s(0.5 s+1))),
the target is assumed to keep its speed over the horizon. The model is discretised exactly
(zero-order hold, matrix exponential) at the MPC step ``ts_s``.

The QP is built once, sparse and uncondensed (states, inputs and slacks are all decision
variables), and solved by OSQP through CasADi's ``conic`` interface with constant sparsity;
per call only vectors change (initial state, bounds, linear cost), and the previous
solution warm-starts the next one. The MPC runs on its own grid (default 0.1 s x 30 = 3 s)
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

import casadi as ca
import numpy as np

if __package__:  # in the source tree (fmus.controller.controller_core): from the package
    from . import controller_qp as qp
else:  # a flat module inside the FMU, staged beside this one by fmus/build.py
    import controller_qp as qp

#: ``MpcResult.status`` values (also the controller FMU's ``solver_status``).
STATUS_SOLVED = 0
STATUS_INACCURATE = 1  # OSQP "solved inaccurate" / iteration limit with a usable solution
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
    max_iter: int = 4000  # OSQP iteration limit
    eps_abs: float = 1e-4  # OSQP absolute tolerance
    eps_rel: float = 1e-4  # OSQP relative tolerance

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
    """Receding-horizon ACC controller; one QP per :meth:`step`."""

    def __init__(self, params: MpcParams | None = None):
        self.params = MpcParams() if params is None else params
        self.params.validate()
        self._build()
        self.reset()

    # -- structure, built once -------------------------------------------------------------
    def _build(self) -> None:
        p = self.params
        n = int(p.horizon_steps)
        self.n = n
        lay = self._layout = qp.Layout(n)
        self._ix, self._iu, self._is, self._ir = lay.ix, lay.iu, lay.is_, lay.ir
        nz = self.nz = lay.nz
        ad, bd = qp.discretize(p.tau_s, p.ts_s)
        self._ad = ad
        con = qp.constraints(lay, ad, bd, p.safe_time_gap_s)
        self._n_dyn, self._row_jerk = con.n_dyn, con.row_jerk
        self._row_safety, self._row_speed = con.row_safety, con.row_speed
        row = self.n_con = con.a_dense.shape[0]
        self._a = ca.sparsify(ca.DM(con.a_dense))

        self._lba_base = np.full(row, -np.inf)
        self._uba_base = np.full(row, np.inf)
        self._lba_base[: self._n_dyn] = 0.0
        self._uba_base[: self._n_dyn] = 0.0
        dj = p.jerk_max_mps3 * p.ts_s
        self._lba_base[self._row_jerk: self._row_safety] = -dj
        self._uba_base[self._row_jerk: self._row_safety] = dj
        self._uba_base[self._row_speed:] = p.v_set_mps

        self._lbx = np.full(nz, -np.inf)
        self._ubx = np.full(nz, np.inf)
        self._lbx[self._iu: self._is] = p.a_min_mps2
        self._ubx[self._iu: self._is] = p.a_max_mps2
        self._lbx[self._is:] = 0.0

        self._h_cache: dict[tuple[bool, bool], ca.DM] = {}
        self._g_cache: dict[bool, np.ndarray] = {}
        self._hessian(True, True)  # fixes the sparsity pattern shared by every mode
        self._a_coo = qp.coo(self._a)  # for the KKT residual check
        self._build_solver()

    def _build_solver(self) -> None:
        p, nz, row = self.params, self.nz, self.n_con
        opts = {
            "osqp": {"verbose": False, "eps_abs": p.eps_abs, "eps_rel": p.eps_rel,
                     "max_iter": int(p.max_iter), "polish": False},
            "warm_start_primal": True,
            "warm_start_dual": True,
            "error_on_fail": False,
        }
        self._solver = ca.conic("acc_mpc", "osqp", {"h": self._h_sp,
                                                    "a": self._a.sparsity()}, opts)
        # One packed numeric input and output, evaluated through CasADi's zero-copy buffer
        # API: converting nine numpy vectors to DM on every call costs more than the solve.
        sizes = [nz, nz, nz, nz, nz, row, row, row]  # g lbx ubx x0 lam_x0 lba uba lam_a0
        offsets = np.concatenate([[0], np.cumsum(sizes)])
        self._arg = np.zeros(int(offsets[-1]))
        views = [self._arg[offsets[i]: offsets[i + 1]] for i in range(len(sizes))]
        (self._g_in, self._lbx_in, self._ubx_in, self._x0_in, self._lam_x0_in,
         self._lba_in, self._uba_in, self._lam_a0_in) = views
        self._offsets = offsets
        self._res = np.zeros(2 * nz + row)
        self._buffers: dict[tuple[bool, bool], tuple] = {}

    def update(self, **changes) -> None:
        """Change settings while running (a driver's set speed or time gap, say): the QP is
        rebuilt (tens of ms), the warm start and the last command are kept."""
        params = replace(self.params, **changes)
        params.validate()
        state = self.get_state()
        prepared = {use_ref for _, use_ref in getattr(self, "_buffers", {})}
        self.params = params
        self._build()
        if state["z"].shape == (self.nz,):
            self.set_state(state)
        else:  # new horizon: no warm start, the command and the sample clock kept
            kept = {"clock": state["clock"], "u_prev": state["u_prev"]}
            self.reset()
            self.set_state({**self.get_state(), **kept})
        for use_ref in prepared:
            self.prepare(use_ref)

    def prepare(self, use_ref: bool = False) -> None:
        """Build the solver calls of both target modes now (about 7 ms each), so that the
        first step after a cut-in does not pay for it; otherwise they are built on first use."""
        for has_target in (True, False):
            self._solve_function(has_target, use_ref)

    def _solve_function(self, has_target: bool, use_ref: bool):
        """Buffered solver call for a mode (H is constant per mode, A for all)."""
        key = (has_target, use_ref)
        if key not in self._buffers:
            o = self._offsets
            packed = ca.MX.sym("packed", self._arg.size)
            part = [packed[int(o[i]): int(o[i + 1])] for i in range(len(o) - 1)]
            out = self._solver(h=self._hessian(has_target, use_ref), a=self._a, g=part[0],
                               lbx=part[1], ubx=part[2], x0=part[3], lam_x0=part[4],
                               lba=part[5], uba=part[6], lam_a0=part[7])
            fn = ca.Function(f"acc_mpc_{int(has_target)}{int(use_ref)}", [packed],
                             [ca.vertcat(out["x"], out["lam_x"], out["lam_a"])])
            buf, trigger = fn.buffer()
            buf.set_arg(0, memoryview(self._arg))
            buf.set_res(0, memoryview(self._res))
            self._buffers[key] = (fn, buf, trigger, qp.coo(self._hessian(has_target, use_ref)))
        return self._buffers[key]

    def _hessian(self, has_target: bool, use_ref: bool) -> ca.DM:
        """H of the cost 0.5 z'Hz + g'z for a mode, on one fixed sparsity pattern."""
        key = (has_target, use_ref)
        if key not in self._h_cache:
            if not hasattr(self, "_h_sp"):
                # structural pattern: every entry any mode (and any weight) can fill
                mask = qp.hessian_dense(self.params, self._layout, True, True, structural=True) != 0
                cols, rows = np.nonzero(mask.T)  # column-major, as CasADi stores nonzeros
                self._h_entries = (rows, cols)
                self._h_sp = ca.Sparsity.triplet(self.nz, self.nz, rows.tolist(), cols.tolist())
            h = qp.hessian_dense(self.params, self._layout, has_target, use_ref)
            rows, cols = self._h_entries
            self._h_cache[key] = ca.DM(self._h_sp, h[rows, cols].tolist())
        return self._h_cache[key]

    def _linear_cost(self, has_target: bool) -> np.ndarray:
        """Constant part of the linear cost for a mode (cached)."""
        if has_target not in self._g_cache:
            self._g_cache[has_target] = qp.linear_cost(self.params, self._layout, has_target)
        return self._g_cache[has_target]

    # -- state ------------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the warm start and the last command (start of a new run)."""
        self._z = np.zeros(self.nz)
        self._lam_a = np.zeros(self.n_con)
        self._lam_x = np.zeros(self.nz)
        self._u_prev = 0.0
        self._started = False  # a command exists (a first solve happened)
        self._clock_s = 0.0  # time of this call on the sample clock
        self._next_sample_s = 0.0  # next sample instant: solve at the first call at/after it
        self._solved_at_s = 0.0  # clock time of the last solve
        self._last_status = STATUS_SOLVED
        self._last_fallback = False

    def get_state(self) -> dict[str, np.ndarray]:
        """Copy of everything :meth:`step` depends on besides its arguments."""
        return {
            "z": self._z.copy(),
            "lam_a": self._lam_a.copy(),
            "lam_x": self._lam_x.copy(),
            "u_prev": np.array(self._u_prev),
            "clock": np.array([self._started, self._clock_s, self._next_sample_s,
                               self._solved_at_s, self._last_status, self._last_fallback],
                              dtype=float),
        }

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore what :meth:`get_state` returned (the horizon must match)."""
        z = np.asarray(state["z"], dtype=float)
        if z.shape != (self.nz,):
            raise ValueError(f"MPC state 'z' has shape {z.shape}, expected ({self.nz},)")
        self._z = z.copy()
        self._lam_a = np.asarray(state["lam_a"], dtype=float).copy()
        self._lam_x = np.asarray(state["lam_x"], dtype=float).copy()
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
        lo, hi = self._load_qp(x0, bool(has_target), a_ref, dt)
        _fn, _buf, trigger, h_coo = self._solve_function(bool(has_target), use_ref)

        t0 = time.perf_counter()
        trigger()
        solve_time_s = time.perf_counter() - t0
        return self._apply(h_coo, lo, hi, solve_time_s)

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

    def _load_qp(self, x0: np.ndarray, has_target: bool, a_ref: np.ndarray | None,
                 dt: float) -> tuple[float, float]:
        """Write the QP's vectors for this solve into the solver's input buffer; returns the
        bounds (lo, hi) of the first command."""
        p = self.params
        lba, uba = self._lba_in, self._uba_in
        lba[:] = self._lba_base
        uba[:] = self._uba_base
        rhs = self._ad @ x0
        lba[:N_STATES] = rhs
        uba[:N_STATES] = rhs
        if has_target:
            lba[self._row_safety: self._row_speed] = p.safe_standstill_m
        lbx, ubx = self._lbx_in, self._ubx_in
        lbx[:] = self._lbx
        ubx[:] = self._ubx
        du = p.jerk_max_mps3 * dt
        lo = max(p.a_min_mps2, self._u_prev - du)
        hi = min(p.a_max_mps2, self._u_prev + du)
        if lo > hi:  # previous command outside the (changed) limits: box only
            lo, hi = p.a_min_mps2, p.a_max_mps2
        lbx[self._iu], ubx[self._iu] = lo, hi
        g = self._g_in
        g[:] = self._linear_cost(has_target)
        g[self._iu] += -2 * p.w_jerk * self._u_prev
        if a_ref is not None:
            g[self._ix(1, 3): self._iu: N_STATES] += -2 * p.w_ref * a_ref
        self._x0_in[:] = self._z
        self._lam_x0_in[:] = self._lam_x
        self._lam_a0_in[:] = self._lam_a
        return lo, hi

    def _apply(self, h_coo, lo: float, hi: float, solve_time_s: float) -> MpcResult:
        """Classify the solver's result; the first command (or the fallback) and the warm
        start for the next solve."""
        p = self.params
        lbx, ubx, lba, uba, g = self._lbx_in, self._ubx_in, self._lba_in, self._uba_in, self._g_in
        nz = self.nz
        z = self._res[:nz].copy()
        lam_x = self._res[nz: 2 * nz].copy()
        lam_a = self._res[2 * nz:].copy()
        status = self._classify(z, lam_x, lam_a, h_coo, g, lbx, ubx, lba, uba)
        if status == STATUS_FAILED:
            # fallback: maximum braking, flagged; the next solve starts cold
            self._u_prev = p.a_min_mps2
            self._z = np.zeros(self.nz)
            self._lam_a = np.zeros(self.n_con)
            self._lam_x = np.zeros(self.nz)
            self._last_status, self._last_fallback = STATUS_FAILED, True
            return MpcResult(p.a_min_mps2, STATUS_FAILED, solve_time_s, True)
        u0 = float(min(max(z[self._iu], lo), hi))
        self._z, self._lam_x, self._lam_a = z, lam_x, lam_a
        self._u_prev = u0
        self._last_status, self._last_fallback = status, False
        return MpcResult(u0, status, solve_time_s, False)

    def _classify(self, z, lam_x, lam_a, h_coo, g, lbx, ubx, lba, uba) -> int:
        """Solver status from the KKT residuals of the returned point (solver-independent).

        Solved: primal and dual residuals within OSQP's own termination tolerances
        (eps_abs + eps_rel * scale, unscaled, as OSQP checks them) with a margin of 10 for
        the difference between OSQP's internal iterate and the returned x; inaccurate:
        constraint violation below ``INACCURATE_TOL`` (usable); else failed.
        """
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(lam_a))
                and np.all(np.isfinite(lam_x))):
            return STATUS_FAILED
        p = self.params
        az = qp.matvec(self._a_coo, z)
        primal = max(float(np.max(np.maximum(lba - az, 0.0) + np.maximum(az - uba, 0.0))),
                     float(np.max(np.maximum(lbx - z, 0.0) + np.maximum(z - ubx, 0.0))))
        hz = qp.matvec(h_coo, z)
        at_lam = qp.matvec(self._a_coo, lam_a, transpose=True)
        dual = float(np.max(np.abs(hz + g + at_lam + lam_x)))
        scale_p = max(float(np.max(np.abs(az))), float(np.max(np.abs(z))), 1.0)
        scale_d = max(float(np.max(np.abs(hz))), float(np.max(np.abs(at_lam))),
                      float(np.max(np.abs(g))), 1.0)
        tol_p = 10 * (p.eps_abs + p.eps_rel * scale_p)
        tol_d = 10 * (p.eps_abs + p.eps_rel * scale_d)
        if primal <= tol_p and dual <= tol_d:
            return STATUS_SOLVED
        if primal <= INACCURATE_TOL:
            return STATUS_INACCURATE
        return STATUS_FAILED

    def predicted(self) -> dict[str, np.ndarray]:
        """The last solution's trajectories over the horizon (for plots and tests)."""
        n = self.n
        x = self._z[: N_STATES * n].reshape(n, N_STATES)
        return {
            "t_s": self.params.ts_s * np.arange(1, n + 1),
            "gap_m": x[:, 0], "v_rel_mps": x[:, 1], "v_mps": x[:, 2], "a_mps2": x[:, 3],
            "u_mps2": self._z[self._iu: self._is].copy(),
            "safety_slack_m": self._z[self._is: self._ir].copy(),
        }
