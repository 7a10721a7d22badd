"""Exact solver of the MPC's condensed QP: a primal active-set method on its dual.

The QP (``controller_qp.Condensed``): min 0.5 u'Hu + g'u + sum_soft w_i max(0, a_i u - b_i)
s.t. a_i u <= b_i on the hard rows, H positive definite. Its dual is a QP in the row
multipliers y with simple bounds only (Lagrange duality; the L1 penalty bounds a soft row's
multiplier by w_i, so the slacks need no variables):

    min_y 0.5 y'My + q'y  s.t.  0 <= y_i <= ub_i,   M = A H^-1 A',  q = b + A H^-1 g,

with u(y) = -H^-1 (g + A'y) and the dual gradient My + q = b - A u(y): the rows' slack
(Goldfarb and Idnani's dual view; Nocedal and Wright, Numerical Optimization, 2nd ed.,
section 16.5, the active-set method for bound constraints). The free set F (rows whose
multiplier is not held at a bound) is kept linearly independent, so M_FF is positive
definite and factored by a Cholesky factor that grows and shrinks with F. Each iteration
either steps to the minimum over F (stopped by the first multiplier that reaches a bound,
which then leaves F) or, there, frees the most violated row (a hard or a not-yet-saturated
soft row with negative slack, or a saturated soft row that is no longer violated). A row
that depends linearly on F is freed along the null direction of M instead, until a
multiplier of F reaches a bound. The result is exact to rounding: the optimum's u is
unique (H > 0) although y need not be.

Warm start: the previous solve's y and F (``y``, ``free``); rows of F that turn out
dependent, and rows absent in this mode, start at y = 0. The same algorithm is written
once more in C for the native controller (fmus/native/controller/active_set.c).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: A row counts as violated when its slack is below -OPT_TOL (above +OPT_TOL for a saturated
#: soft row) [the rows' units: m, m/s, m/s^2]; the optimum is exact to rounding, far below.
OPT_TOL = 1e-9
#: A row whose Schur complement in M_FF is below this fraction of its diagonal depends
#: linearly on the free rows (rounding of a dependent row leaves ~1e-16 relative).
DEPENDENCE_TOL = 1e-10


@dataclass
class Solution:
    u: np.ndarray  # the commands
    y: np.ndarray  # the rows' multipliers
    free: np.ndarray  # bool, the free set F at the end (the next warm start)
    slack: np.ndarray  # b - A u per row (negative on a soft row: its slack variable)
    iterations: int
    converged: bool  # False: iteration limit reached or the hard rows are infeasible


class _Factor:
    """Cholesky factor L of M_FF for an ordered free set F, M_ij = a_i . k_j, kept as its
    inverse only (it grows by a row per added row; the C keeps L and substitutes: at these
    sizes numpy's per-call cost, not the arithmetic, decides)."""

    def __init__(self, a: np.ndarray, k: np.ndarray, capacity: int):
        self.a, self.k = a, k
        self.rows: list[int] = []
        self.l_inv = np.zeros((capacity, capacity))

    def column(self, i: int) -> np.ndarray:
        return self.k[self.rows] @ self.a[i] if self.rows else np.zeros(0)

    def try_add(self, i: int) -> bool:
        """Append row i to F if it is independent of F; False (F unchanged) if not."""
        f = len(self.rows)
        if f >= self.a.shape[1]:  # n independent rows span the command space
            return False
        l_inv = self.l_inv[:f, :f]
        w = l_inv @ self.column(i)  # L^-1 M_Fi
        m_ii = float(self.a[i] @ self.k[i])
        schur = m_ii - float(w @ w)
        if not schur > DEPENDENCE_TOL * m_ii:
            return False
        s = np.sqrt(schur)
        self.l_inv[f, :f], self.l_inv[f, f] = -(w @ l_inv) / s, 1.0 / s
        self.rows.append(i)
        return True

    def start(self, rows: list[int]) -> list[int]:
        """F = rows (the warm start), factored at once where they are independent (the
        same factor as adding them one by one, to rounding); else one by one, dropping
        the dependent ones. Returns the rows dropped."""
        f = len(rows)
        if 0 < f <= self.a.shape[1]:
            m_ff = self.k[rows] @ self.a[rows].T
            try:
                l_ = np.linalg.cholesky(0.5 * (m_ff + m_ff.T))
            except np.linalg.LinAlgError:
                l_ = None
            if l_ is not None and np.all(np.diag(l_) ** 2 > DEPENDENCE_TOL * np.diag(m_ff)):
                self.l_inv[:f, :f] = np.linalg.solve(l_, np.eye(f))
                self.rows = list(rows)
                return []
        return [r for r in rows if not self.try_add(r)]

    def remove(self, i: int) -> list[int]:
        """Drop row i from F: the factor's rows before i stay (so do its inverse's), the
        rows after it are added again in order (independent: a subset of an independent
        set); returns the rows that rounding made dependent all the same (dropped too)."""
        pos = self.rows.index(i)
        rest = self.rows[pos + 1:]
        del self.rows[pos:]
        return [r for r in rest if not self.try_add(r)]

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """M_FF^-1 rhs."""
        f = len(self.rows)
        l_inv = self.l_inv[:f, :f]
        return l_inv.T @ (l_inv @ rhs)


def _leave(factor: _Factor, j: int, y: np.ndarray, ub: np.ndarray,
           in_f: np.ndarray) -> None:
    """Row j leaves F (its multiplier at a bound); a row dropped with it for rounding goes
    to its nearer bound (y stays feasible: the method goes on from there)."""
    in_f[j] = False
    for r in factor.remove(j):
        in_f[r] = False
        y[r] = ub[r] if ub[r] - y[r] < y[r] else 0.0


def _null_step(factor: _Factor, i: int, y: np.ndarray, ub: np.ndarray,
               in_f: np.ndarray) -> int:
    """Row i, violated, depends on F: move along the null direction of M (M d = 0 on F and
    i; the dual objective falls linearly) until a multiplier reaches a bound. Returns 1 if
    i joined F (a step to the minimum over F is due), 0 if y_i went from one bound to the
    other, -1 if nothing bounds the move (the hard rows cannot all hold)."""
    sigma = 1.0 if y[i] == 0.0 else -1.0
    d_f = -sigma * factor.solve(factor.column(i))
    t, j = _ratio(y, ub, factor.rows, d_f, ub[i])
    if not np.isfinite(t):
        return -1
    y[factor.rows] += t * d_f
    y[i] += sigma * t
    if j < 0:
        y[i] = ub[i] if sigma > 0 else 0.0
        return 0
    y[j] = 0.0 if d_f[factor.rows.index(j)] < 0 else ub[j]
    _leave(factor, j, y, ub, in_f)  # j leaves F, and i, now independent of F, joins it
    if not factor.try_add(i):
        return -1
    in_f[i] = True
    return 1


def _ratio(y: np.ndarray, ub: np.ndarray, rows: list[int], d: np.ndarray,
           limit: float) -> tuple[float, int]:
    """Largest t <= limit with 0 <= y_rows + t d <= ub_rows, and the row that stops it
    (-1: none; the first of equals)."""
    if not rows:
        return max(limit, 0.0), -1
    yr, tj = y[rows], np.full(len(d), np.inf)
    down, up = d < 0.0, d > 0.0
    tj[down] = yr[down] / -d[down]
    tj[up] = (ub[rows][up] - yr[up]) / d[up]
    r = int(np.argmin(tj))
    if tj[r] < limit:
        return max(float(tj[r]), 0.0), rows[r]
    return max(limit, 0.0), -1


def solve(a: np.ndarray, k: np.ndarray, u_free: np.ndarray, b: np.ndarray, ub: np.ndarray,
          present: np.ndarray, y0: np.ndarray, free0: np.ndarray,
          max_iter: int) -> Solution:
    """The QP's exact solution. ``a``: rows (m, n); ``k`` = A H^-1; ``u_free`` = -H^-1 g,
    the unconstrained minimum; ``b``, ``ub`` (multiplier upper bounds, inf: hard row);
    ``present``: rows of this problem; ``y0``, ``free0``: the warm start."""
    y = np.where(present, np.clip(y0, 0.0, ub), 0.0)
    factor = _Factor(a, k, a.shape[1])
    for i in factor.start([int(i) for i in np.flatnonzero(free0 & present)]):
        y[i] = 0.0
    in_f = np.zeros(len(y), dtype=bool)
    in_f[factor.rows] = True
    y[~in_f & present & (y < ub)] = 0.0  # a row not in F sits at a bound
    need_step, converged, it = bool(factor.rows), False, 0
    while it < max_iter:
        it += 1
        u = u_free - y @ k  # the whole product: cheaper than picking the nonzero rows
        slack = b - a @ u
        if not need_step:  # at the minimum over F: free the most violated row
            viol = np.where(y > 0.0, slack, -slack)  # at 0: -slack; saturated: slack
            viol[in_f | ~present] = -np.inf
            i = int(np.argmax(viol))
            if not viol[i] > OPT_TOL:
                converged = True
                break
            if not factor.try_add(i):
                status = _null_step(factor, i, y, ub, in_f)
                if status < 0:
                    break
                need_step = status > 0
                continue
            in_f[i] = True  # then the step below, from this slack
        # to the minimum over F: M_FF p = -slack_F
        p = factor.solve(-slack[factor.rows])
        t, j = _ratio(y, ub, factor.rows, p, 1.0)
        y[factor.rows] += t * p
        need_step = j >= 0
        if need_step:  # a multiplier reached its bound: it leaves F
            y[j] = 0.0 if p[factor.rows.index(j)] < 0 else ub[j]
            _leave(factor, j, y, ub, in_f)
    u = u_free - y @ k
    return Solution(u, y, in_f, b - a @ u, it, converged)
