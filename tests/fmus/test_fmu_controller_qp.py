"""The MPC's condensed QP and its active-set solver: the same optimum as an independent
solver (qpOASES through CasADi) on the sparse QP, warm start = cold start, the KKT
conditions, dependent and infeasible rows."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from fmus.controller import controller_active_set as active_set
from fmus.controller import controller_qp as qp
from fmus.controller.controller_core import (
    STATUS_SOLVED,
    MpcController,
    MpcParams,
    _cholesky_solve,
    classify,
)


def _qpoases(h, g, a, lba, uba, lbx, ubx) -> np.ndarray:
    solver = ca.conic("reference", "qpoases", {"h": ca.DM(h).sparsity(),
                                               "a": ca.DM(a).sparsity()},
                      {"printLevel": "none", "error_on_fail": True})
    return np.array(solver(h=ca.DM(h), a=ca.DM(a), g=g, lba=lba, uba=uba, lbx=lbx,
                           ubx=ubx)["x"]).ravel()


def _sparse_plan(p: MpcParams, x0, has_target, a_ref, u_prev, lo, hi) -> np.ndarray:
    """The commands of the sparse QP (states, commands, slacks as variables) by qpOASES."""
    n = p.horizon_steps
    lay = qp.Layout(n)
    ad, bd = qp.discretize(p.tau_s, p.ts_s)
    con = qp.constraints(lay, ad, bd, p.safe_time_gap_s)
    h = qp.hessian_dense(p, lay, has_target, a_ref is not None)
    g = qp.linear_cost(p, lay, has_target)
    g[lay.iu] += -2 * p.w_jerk * u_prev
    if a_ref is not None:
        g[[lay.ix(k, 3) for k in range(1, n + 1)]] += -2 * p.w_ref * a_ref
    rows = con.a_dense.shape[0]
    lba, uba = np.full(rows, -np.inf), np.full(rows, np.inf)
    lba[: con.n_dyn] = uba[: con.n_dyn] = 0.0
    lba[:4] = uba[:4] = ad @ x0
    dj = p.jerk_max_mps3 * p.ts_s
    lba[con.row_jerk: con.row_safety], uba[con.row_jerk: con.row_safety] = -dj, dj
    if has_target:
        lba[con.row_safety: con.row_speed] = p.safe_standstill_m
    uba[con.row_speed:] = p.v_set_mps
    lbx, ubx = np.full(lay.nz, -np.inf), np.full(lay.nz, np.inf)
    lbx[lay.iu: lay.is_], ubx[lay.iu: lay.is_] = p.a_min_mps2, p.a_max_mps2
    lbx[lay.is_:] = 0.0
    lbx[lay.iu], ubx[lay.iu] = lo, hi
    return _qpoases(h, g, con.a_dense, lba, uba, lbx, ubx)[lay.iu: lay.is_]


def _solve(ctl: MpcController, x0, has_target, a_ref, u_prev, dt, y0=None, free0=None):
    c = ctl._qp(has_target, a_ref is not None)
    ctl._u_prev = u_prev
    g, b, lo, hi = ctl._vectors(c, x0, a_ref, dt)
    m = c.rows.m
    sol = active_set.solve(c.a, c.k, -_cholesky_solve(c.h_chol, g), b, c.y_ub, c.present,
                           np.zeros(m) if y0 is None else y0,
                           np.zeros(m, bool) if free0 is None else free0, 4000)
    return c, g, b, lo, hi, sol


@pytest.mark.parametrize("seed", range(4))
def test_condensed_qp_has_the_sparse_qps_optimum(seed):
    """Random states across both modes (far, close, faster, slower, above the set speed):
    the active set on the condensed QP and qpOASES on the sparse QP agree."""
    rng = np.random.default_rng(seed)
    p = MpcParams()
    ctl = MpcController(p)
    for case in range(6):
        has_target, use_ref = case % 3 != 0, case % 2 == 0
        x0 = np.array([rng.uniform(3, 60), rng.uniform(-8, 4), rng.uniform(0, 35),
                       rng.uniform(-3, 1.5)])
        a_ref = rng.uniform(-3, 1, 30) if use_ref else None
        u_prev = rng.uniform(-3.5, 2.0)
        c, g, b, lo, hi, sol = _solve(ctl, x0, has_target, a_ref, u_prev, 0.1)
        assert sol.converged
        assert classify(c, g, b, sol.u, sol.y, 1e-9, 1e-9) == STATUS_SOLVED
        reference = _sparse_plan(p, x0, has_target, a_ref, u_prev, lo, hi)
        np.testing.assert_allclose(sol.u, reference, rtol=0, atol=1e-7)


def test_warm_start_gives_the_cold_start_solution():
    """Along a cut-in closed loop, every warm-started solve equals a cold one."""
    from fmus.plant.plant_core import Plant

    ctl = MpcController(MpcParams(sample_period_s=0.0))
    plant = Plant(v0_mps=30.0)
    x_pv, warm_iterations, cold_iterations = 2.3 + 9.0 + 2.05, 0, 0
    for k in range(120):
        s = plant.sense(None, (x_pv, 26.0, 4.1, k >= 10))
        x0 = np.array([s.gap_m if s.has_target else 200.0, s.v_rel_mps, plant.v_mps,
                       plant.a_mps2])
        if s.has_target:
            p = ctl.params
            x0[0] = min(x0[0], p.standstill_m + p.time_gap_s * x0[2] + p.max_spacing_error_m)
        u_prev = ctl.last_command_mps2
        _, _, _, _, _, cold = _solve(ctl, x0, s.has_target, None, u_prev, 0.04)
        _, _, _, _, _, warm = _solve(ctl, x0, s.has_target, None, u_prev, 0.04,
                                     ctl._y, ctl._free)
        np.testing.assert_allclose(warm.u, cold.u, rtol=0, atol=1e-9)
        warm_iterations += warm.iterations
        cold_iterations += cold.iterations
        ctl._u_prev = u_prev
        r = ctl.step(*x0, s.has_target, None, 0.04)
        plant.step(r.a_cmd_mps2, 0.04, None, (x_pv, 26.0, 4.1, k >= 10))
        x_pv += 26.0 * 0.04
    assert warm_iterations < cold_iterations / 2  # the warm start is what makes it fast


def _random_qp(rng, n, m, dependent=False):
    """A strictly convex QP whose rows a u <= b hold at a random point (feasible); its
    unconstrained minimum violates some of them. ``dependent``: three more rows that
    repeat or combine others, with their own right-hand sides."""
    l_ = rng.normal(size=(n, n))
    h = l_ @ l_.T + n * np.eye(n)
    a = rng.normal(size=(m, n))
    if dependent:
        a = np.vstack([a, a[0], a[1] + a[2], 2 * a[3]])
    return h, rng.normal(size=n) * 5, a, a @ rng.normal(size=n) + rng.uniform(0, 1, len(a))


@pytest.mark.parametrize("seed", range(8))
def test_dependent_rows_and_soft_rows(seed):
    """Rows that repeat or combine others (degenerate: the null-direction step) and soft
    rows with L1 penalties: the optimum of the slack formulation solved by qpOASES."""
    rng = np.random.default_rng(10 + seed)
    n = 5
    h, g, a, b = _random_qp(rng, n, 6, dependent=True)
    m = len(b)
    ub = np.where(np.arange(m) % 4 == 3, 3.0, np.inf)  # every 4th row soft, penalty 3
    k = np.linalg.solve(h, a.T).T
    sol = active_set.solve(a, k, -np.linalg.solve(h, g), b, ub, np.ones(m, bool),
                           np.zeros(m), np.zeros(m, bool), 1000)
    assert sol.converged
    soft = np.flatnonzero(np.isfinite(ub))
    # the same QP with slack variables s >= 0 on the soft rows, cost ub s
    hs = np.zeros((n + len(soft), n + len(soft)))
    hs[:n, :n] = h
    a_s = np.zeros((m, n + len(soft)))
    a_s[:, :n] = a
    a_s[soft, n + np.arange(len(soft))] = -1.0
    z = _qpoases(hs, np.concatenate([g, ub[soft]]), a_s, np.full(m, -np.inf), b,
                 np.r_[np.full(n, -np.inf), np.zeros(len(soft))], np.full(n + len(soft), np.inf))
    np.testing.assert_allclose(sol.u, z[:n], rtol=0, atol=1e-7)


def test_a_violated_row_that_depends_on_the_free_rows():
    """min 0.5 |u - (1, 1)|^2 s.t. u1 <= 0, u2 <= 0, 0.1 (u1 + u2) <= -0.01: the last row
    is violated once the first two are active and depends on them, so the method takes a
    null-direction step (one of them leaves); the optimum is u = (-0.05, -0.05)."""
    a = np.array([[1.0, 0.0], [0.0, 1.0], [0.1, 0.1]])
    b = np.array([0.0, 0.0, -0.01])
    sol = active_set.solve(a, a.copy(), np.ones(2), b, np.full(3, np.inf), np.ones(3, bool),
                           np.zeros(3), np.zeros(3, bool), 100)
    assert sol.converged
    np.testing.assert_allclose(sol.u, [-0.05, -0.05], rtol=0, atol=1e-12)
    assert list(sol.free) == [False, False, True]


def test_warm_start_from_a_dependent_free_set_is_repaired():
    """A warm start whose free rows are dependent (e.g. a state from other data) still
    reaches the optimum: the dependent rows start at a bound."""
    rng = np.random.default_rng(3)
    n = 4
    h, g, a, b = _random_qp(rng, n, 5)
    a, b = np.vstack([a, a[0]]), np.r_[b, b[0]]
    m, ub = len(b), np.full(len(b), np.inf)
    k, u_free = np.linalg.solve(h, a.T).T, -np.linalg.solve(h, g)
    cold = active_set.solve(a, k, u_free, b, ub, np.ones(m, bool), np.zeros(m),
                            np.zeros(m, bool), 1000)
    warm = active_set.solve(a, k, u_free, b, ub, np.ones(m, bool), np.full(m, 2.0),
                            np.ones(m, bool), 1000)
    assert cold.converged and warm.converged
    np.testing.assert_allclose(warm.u, cold.u, rtol=0, atol=1e-9)


def test_infeasible_hard_rows_are_reported():
    """u <= -1 and u >= 1 (H = 1, g = 0): no solution; the solver says so instead of
    looping."""
    a, b = np.array([[1.0], [-1.0]]), np.array([-1.0, -1.0])
    sol = active_set.solve(a, a.copy(), np.zeros(1), b, np.full(2, np.inf), np.ones(2, bool),
                           np.zeros(2), np.zeros(2, bool), 100)
    assert not sol.converged
    assert sol.iterations < 100


def test_not_strictly_convex_is_refused():
    with pytest.raises(ValueError, match="w_accel"):
        MpcController(MpcParams(w_accel=0.0, w_jerk=0.0))
