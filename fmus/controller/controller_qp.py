"""The MPC's quadratic program, structure only: the exactly discretised prediction model,
the layout of the decision vector, the constraint matrix and the cost terms (no solver, no
FMI here; the controller core, ``controller_core.py``, builds and solves the QP from them).

Decision vector z = [x_1..x_N (4N) | u_0..u_{N-1} (N) | s_1..s_N (N) | r_1..r_N (N)]: the
states at the horizon steps, the commands, the safety slacks and the set-speed slacks.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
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


def coo(m: ca.DM) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[int, int]]:
    """(rows, cols, values, shape) of a sparse CasADi matrix."""
    sp = m.sparsity()
    rows, cols = (np.asarray(x, dtype=np.intp) for x in sp.get_triplet())
    return rows, cols, np.asarray(m.nonzeros(), dtype=float), (sp.size1(), sp.size2())


def matvec(sparse, x: np.ndarray, transpose: bool = False) -> np.ndarray:
    """Sparse matrix (:func:`coo`, transposed) times vector with numpy only (microseconds)."""
    rows, cols, values, shape = sparse
    if transpose:
        return np.bincount(cols, weights=values * x[rows], minlength=shape[1])
    return np.bincount(rows, weights=values * x[cols], minlength=shape[0])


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


def hessian_dense(p, lay: Layout, has_target: bool, use_ref: bool,
                  structural: bool = False) -> np.ndarray:
    """H of the cost 0.5 z'Hz + g'z for a mode (``p``: the MpcParams); ``structural``: every
    entry any mode and any weight can fill, set to a non-zero."""
    n = lay.n
    w = (lambda value, on: 1.0) if structural else (lambda value, on: value if on else 0.0)
    w_gap = w(p.w_gap, has_target)
    w_v_rel = w(p.w_v_rel, has_target)
    w_speed = w(p.w_speed, not has_target)
    w_ref = w(p.w_ref, use_ref)
    w_accel, w_jerk = w(p.w_accel, True), w(p.w_jerk, True)
    tg = p.time_gap_s if not structural else 1.0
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
