"""The MPC's quadratic program: the exactly discretised prediction model, the QP in its
sparse form (states, commands and slacks as decision variables: the definition of the cost
and the constraints) and its condensed form, which the controller solves (no solver, no FMI
here; ``controller_core.py`` builds and solves the QP from them).

Sparse decision vector z = [x_1..x_N (4N) | u_0..u_{N-1} (N) | s_1..s_N (N) | r_1..r_N (N)]:
the states at the horizon steps, the commands, the safety slacks and the set-speed slacks.

Condensed: the states are eliminated with the model, x = Phi x0 + Gamma u, and the slacks
with their L1 penalty go into the bounds of the multipliers (see :class:`Condensed`): a
strictly convex QP in the N commands alone, min 0.5 u'Hu + g'u s.t. A u <= b (+ slack on
the soft rows), which ``controller_active_set.py`` solves exactly in its dual.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

N_STATES = 4


def discretize(tau_s: float, ts_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation of the ACC state model at step ``ts_s``."""
    a_c = np.zeros((N_STATES, N_STATES))
    a_c[0, 1] = 1.0  # gap' = v_rel
    a_c[1, 3] = -1.0  # v_rel' = a_target - a (target at constant speed)
    a_c[2, 3] = 1.0  # v' = a
    a_c[3, 3] = -1.0 / tau_s  # a' = (u - a) / tau
    b_c = np.zeros(N_STATES)
    b_c[3] = 1.0 / tau_s
    m = np.zeros((N_STATES + 1, N_STATES + 1))
    m[:N_STATES, :N_STATES] = a_c * ts_s
    m[:N_STATES, N_STATES] = b_c * ts_s
    e = expm(m)
    return e[:N_STATES, :N_STATES], e[:N_STATES, N_STATES]


def expm(m: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring of a Taylor series (small matrices)."""
    norm = np.linalg.norm(m, 1)
    squarings = max(0, int(math.ceil(math.log2(norm))) + 1) if norm > 0.5 else 0
    scaled = m / (2.0**squarings)
    result = np.eye(m.shape[0])
    term = np.eye(m.shape[0])
    for k in range(1, 20):
        term = term @ scaled / k
        result = result + term
    for _ in range(squarings):
        result = result @ result
    return result


@dataclass(frozen=True)
class Layout:
    """Where each part of the decision vector lies, for a horizon of ``n`` steps."""

    n: int

    def ix(self, k: int, i: int) -> int:
        """Index of state i at horizon step k (1..N)."""
        return (k - 1) * N_STATES + i

    @property
    def iu(self) -> int:  # offset of u
        return N_STATES * self.n

    @property
    def is_(self) -> int:  # offset of the safety slacks s
        return N_STATES * self.n + self.n

    @property
    def ir(self) -> int:  # offset of the set-speed slacks r
        return N_STATES * self.n + 2 * self.n

    @property
    def nz(self) -> int:
        return N_STATES * self.n + 3 * self.n


@dataclass(frozen=True)
class Constraints:
    """The constraint matrix (dense) and where each group of rows starts."""

    a_dense: np.ndarray
    n_dyn: int  # rows 0..n_dyn: dynamics
    row_jerk: int  # then the jerk rows
    row_safety: int  # then the soft safety gap
    row_speed: int  # then the soft set speed, to the end


def constraints(lay: Layout, ad: np.ndarray, bd: np.ndarray,
                safe_time_gap_s: float) -> Constraints:
    """Rows of dynamics, jerk, soft safety gap and soft set speed."""
    n, nx = lay.n, N_STATES
    rows: list[tuple[int, int, float]] = []
    row = 0
    # dynamics: x_{k+1} - Ad x_k - Bd u_k = 0 (k = 0: rhs Ad x0)
    for k in range(1, n + 1):
        for i in range(nx):
            rows.append((row + i, lay.ix(k, i), 1.0))
            if k > 1:
                for j in range(nx):
                    if ad[i, j] != 0.0:
                        rows.append((row + i, lay.ix(k - 1, j), -ad[i, j]))
            if bd[i] != 0.0:
                rows.append((row + i, lay.iu + k - 1, -bd[i]))
        row += nx
    n_dyn = row
    # jerk: u_k - u_{k-1} in [-J ts, J ts], k = 1..N-1 (k = 0 is a bound on u_0)
    row_jerk = row
    for k in range(1, n):
        rows.append((row, lay.iu + k, 1.0))
        rows.append((row, lay.iu + k - 1, -1.0))
        row += 1
    # safety: gap_k - safe_time_gap v_k + s_k >= safe_standstill
    row_safety = row
    for k in range(1, n + 1):
        rows.append((row, lay.ix(k, 0), 1.0))
        rows.append((row, lay.ix(k, 2), -safe_time_gap_s))
        rows.append((row, lay.is_ + k - 1, 1.0))
        row += 1
    # set speed: v_k - r_k <= v_set
    row_speed = row
    for k in range(1, n + 1):
        rows.append((row, lay.ix(k, 2), 1.0))
        rows.append((row, lay.ir + k - 1, -1.0))
        row += 1
    a_dense = np.zeros((row, lay.nz))
    for r_, c_, v_ in rows:
        a_dense[r_, c_] += v_
    return Constraints(a_dense, n_dyn, row_jerk, row_safety, row_speed)


def hessian_dense(p, lay: Layout, has_target: bool, use_ref: bool) -> np.ndarray:
    """H of the cost 0.5 z'Hz + g'z for a mode (``p``: the MpcParams)."""
    n = lay.n
    w_gap = p.w_gap if has_target else 0.0
    w_v_rel = p.w_v_rel if has_target else 0.0
    w_speed = p.w_speed if not has_target else 0.0
    w_ref = p.w_ref if use_ref else 0.0
    w_accel, w_jerk = p.w_accel, p.w_jerk
    tg = p.time_gap_s
    h = np.zeros((lay.nz, lay.nz))
    for k in range(1, n + 1):
        ig, ivr, iv, ia = (lay.ix(k, i) for i in range(N_STATES))
        h[ig, ig] += 2 * w_gap  # w_gap (gap - time_gap v - standstill)^2
        h[iv, iv] += 2 * w_gap * tg**2 + 2 * w_speed
        h[ig, iv] += -2 * w_gap * tg
        h[iv, ig] += -2 * w_gap * tg
        h[ivr, ivr] += 2 * w_v_rel
        h[ia, ia] += 2 * w_ref
        iu = lay.iu + k - 1
        h[iu, iu] += 2 * w_accel + 2 * w_jerk  # (u_k - u_{k-1})^2, k = 0 against u_prev
        if k > 1:
            h[iu - 1, iu - 1] += 2 * w_jerk
            h[iu, iu - 1] += -2 * w_jerk
            h[iu - 1, iu] += -2 * w_jerk
    return h


def linear_cost(p, lay: Layout, has_target: bool) -> np.ndarray:
    """Constant part of the linear cost g for a mode (``p``: the MpcParams)."""
    g = np.zeros(lay.nz)
    for k in range(1, lay.n + 1):
        ig, iv = lay.ix(k, 0), lay.ix(k, 2)
        if has_target:
            # w_gap (gap - time_gap v - standstill)^2 -> linear -2 w standstill (gap - tg v)
            g[ig] += -2 * p.w_gap * p.standstill_m
            g[iv] += 2 * p.w_gap * p.standstill_m * p.time_gap_s
        else:
            g[iv] += -2 * p.w_speed * p.v_set_mps
    g[lay.is_: lay.ir] = p.w_slack_safety
    g[lay.ir:] = p.w_slack_speed
    return g


# -- the condensed QP ----------------------------------------------------------------------
@dataclass(frozen=True)
class Rows:
    """Where each group of the condensed constraint rows ``a u <= b`` starts (horizon n):
    upper and lower command bounds, jerk up and down, soft safety gap, soft set speed."""

    n: int

    @property
    def u_max(self) -> int:  # u_k <= a_max (k = 0: the jerk-limited upper bound)
        return 0

    @property
    def u_min(self) -> int:  # -u_k <= -a_min
        return self.n

    @property
    def jerk_up(self) -> int:  # u_k - u_{k-1} <= jerk_max ts, k = 1..N-1
        return 2 * self.n

    @property
    def jerk_down(self) -> int:  # u_{k-1} - u_k <= jerk_max ts
        return 3 * self.n - 1

    @property
    def safety(self) -> int:  # -(gap_k - safe_time_gap v_k) <= -safe_standstill + s_k
        return 4 * self.n - 2

    @property
    def speed(self) -> int:  # v_k <= v_set + r_k
        return 5 * self.n - 2

    @property
    def m(self) -> int:
        return 6 * self.n - 2


@dataclass(frozen=True)
class Condensed:
    """The QP of one mode in the commands u alone:

        min 0.5 u'Hu + g'u + sum_soft w_i max(0, a_i u - b_i)  s.t.  a_i u <= b_i (hard rows)

    with g = g0 + g_x0 x0 + g_u_prev u_prev + g_ref a_ref and b = b0 + b_x0 x0 (the first
    command's bounds set per solve). The L1 penalty of a soft row is its slack in the sparse
    QP (w_i s_i, s_i >= 0); in the dual it is the upper bound w_i of that row's multiplier
    (``y_ub``; hard rows: infinity), so the slacks need no variable and no regularisation.
    ``present``: rows of this mode (no target: no safety rows). ``k`` = A H^-1, ``h_chol``
    the lower Cholesky factor of H (the solver's data)."""

    rows: Rows
    h: np.ndarray  # (N, N)
    h_chol: np.ndarray  # (N, N)
    g0: np.ndarray  # (N,)
    g_x0: np.ndarray  # (N, 4)
    g_u_prev: np.ndarray  # (N,)
    g_ref: np.ndarray  # (N, N)
    a: np.ndarray  # (m, N)
    b0: np.ndarray  # (m,)
    b_x0: np.ndarray  # (m, 4)
    y_ub: np.ndarray  # (m,)
    present: np.ndarray  # (m,) bool
    k: np.ndarray  # (m, N)
    phi: np.ndarray  # (4N, 4): x = phi x0 + gamma u
    gamma: np.ndarray  # (4N, N)


def prediction(ad: np.ndarray, bd: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(Phi, Gamma) with [x_1..x_N] = Phi x0 + Gamma [u_0..u_{N-1}] (exact ZOH model)."""
    phi = np.zeros((N_STATES * n, N_STATES))
    gamma = np.zeros((N_STATES * n, n))
    a_k, g_k = np.eye(N_STATES), np.zeros((N_STATES, n))
    for k in range(n):  # x_{k+1} = Ad x_k + Bd u_k
        a_k, g_k = ad @ a_k, ad @ g_k
        g_k[:, k] += bd
        phi[N_STATES * k: N_STATES * (k + 1)] = a_k
        gamma[N_STATES * k: N_STATES * (k + 1)] = g_k
    return phi, gamma


def condense(p, has_target: bool, use_ref: bool) -> Condensed:
    """The condensed QP of a mode (``p``: the MpcParams), from the sparse QP's cost and
    constraints above by substituting z = P u + c(x0)."""
    n = int(p.horizon_steps)
    lay, rows = Layout(n), Rows(n)
    ad, bd = discretize(p.tau_s, p.ts_s)
    phi, gamma = prediction(ad, bd, n)
    big_p = np.zeros((lay.nz, n))  # dz/du
    big_p[: lay.iu] = gamma
    big_p[lay.iu: lay.is_] = np.eye(n)
    big_c = np.zeros((lay.nz, N_STATES))  # dz/dx0
    big_c[: lay.iu] = phi
    h_sparse = hessian_dense(p, lay, has_target, use_ref)
    h = big_p.T @ h_sparse @ big_p
    h = 0.5 * (h + h.T)
    try:
        h_chol = np.linalg.cholesky(h)
    except np.linalg.LinAlgError:
        raise ValueError("invalid MPC parameters: the QP is not strictly convex (need "
                         "w_accel > 0 or w_jerk > 0)") from None
    g_sparse = linear_cost(p, lay, has_target)
    g_sparse[lay.is_:] = 0.0  # the slacks' L1 penalties become multiplier bounds
    accel_rows = [lay.ix(k, 3) for k in range(1, n + 1)]
    con = constraints(lay, ad, bd, p.safe_time_gap_s)
    a_u = con.a_dense @ big_p  # each sparse row in u
    a_x0 = con.a_dense @ big_c  # ... and in x0
    m = rows.m
    a, b0, b_x0 = np.zeros((m, n)), np.zeros(m), np.zeros((m, N_STATES))
    y_ub, present = np.full(m, np.inf), np.ones(m, dtype=bool)
    a[rows.u_max: rows.u_max + n] = np.eye(n)
    b0[rows.u_max: rows.u_max + n] = p.a_max_mps2
    a[rows.u_min: rows.u_min + n] = -np.eye(n)
    b0[rows.u_min: rows.u_min + n] = -p.a_min_mps2
    jerk = slice(con.row_jerk, con.row_safety)
    dj = p.jerk_max_mps3 * p.ts_s
    a[rows.jerk_up: rows.jerk_down], b0[rows.jerk_up: rows.jerk_down] = a_u[jerk], dj
    a[rows.jerk_down: rows.safety], b0[rows.jerk_down: rows.safety] = -a_u[jerk], dj
    safety, speed = slice(con.row_safety, con.row_speed), slice(con.row_speed, None)
    s_rows, v_rows = slice(rows.safety, rows.speed), slice(rows.speed, m)
    # gap - tg v + s >= ss  ->  -(gap - tg v)(u) <= (gap - tg v)(x0) - ss + s
    a[s_rows], b0[s_rows], b_x0[s_rows] = -a_u[safety], -p.safe_standstill_m, a_x0[safety]
    y_ub[s_rows], present[s_rows] = p.w_slack_safety, has_target
    # v - r <= v_set  ->  v(u) <= v_set - v(x0) + r
    a[v_rows], b0[v_rows], b_x0[v_rows] = a_u[speed], p.v_set_mps, -a_x0[speed]
    y_ub[v_rows] = p.w_slack_speed
    k = np.linalg.solve(h, a.T).T  # A H^-1
    g_u_prev = np.zeros(n)
    g_u_prev[0] = -2 * p.w_jerk
    return Condensed(
        rows=rows, h=h, h_chol=h_chol, g0=big_p.T @ g_sparse,
        g_x0=big_p.T @ h_sparse @ big_c, g_u_prev=g_u_prev,
        g_ref=-2 * p.w_ref * big_p[accel_rows].T if use_ref else np.zeros((n, n)),
        a=a, b0=b0, b_x0=b_x0, y_ub=y_ub, present=present, k=k, phi=phi, gamma=gamma)
