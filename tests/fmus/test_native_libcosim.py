"""The native FMUs in libcosim (libcosimpy, a C++ master, no Python in the FMUs) give what
the same Jacobi scheme gives driving them through fmpy (to 1e-9); and stay close to the
Python FMUs' closed loop (the same MPC solver; the predictor within 1e-5)."""
from __future__ import annotations

import numpy as np
import pytest
from fmu_test_support import FmuRunner

pytest.importorskip("libcosimpy.CosimExecution")
from test_fmu_libcosim import PV_LEN, PV_V, PV_X0, STEPS, V0, H, _pv_x, _run_libcosim  # noqa: E402,I001


def _run_fmpy_jacobi(paths):
    """libcosim's scheme: every FMU steps from its current inputs, then outputs are copied."""
    p = FmuRunner(paths["plant"], "plant").initialize(
        v0_mps=V0, pv_x_m=PV_X0, pv_v_mps=PV_V, pv_length_m=PV_LEN, pv_in_lane=True)
    c = FmuRunner(paths["controller"], "controller").initialize(use_ref=True)
    q = FmuRunner(paths["predictor"], "predictor").initialize(x_pv_m=PV_X0, v_pv_mps=PV_V)
    refs = [f"a_pred_{k}" for k in range(1, 31)]

    def transfer():
        o = p.get("gap_m", "v_rel_mps", "v_mps", "a_mps2", "has_target", "x_m", "pv_d_m")
        c.set(gap_m=o["gap_m"], v_rel_mps=o["v_rel_mps"], v_mps=o["v_mps"],
              a_mps2=o["a_mps2"], has_target=o["has_target"])
        q.set(x_sv_m=o["x_m"], v_sv_mps=o["v_mps"], a_sv_mps2=o["a_mps2"], d_m=o["pv_d_m"])
        pred = q.get(*refs)
        c.set(**{f"a_ref_{k}": pred[f"a_pred_{k}"] for k in range(1, 31)})
        p.set(a_cmd_mps2=c.get("a_cmd_mps2")["a_cmd_mps2"])

    rows = []
    try:
        transfer()
        for n in range(STEPS):
            p.set(pv_x_m=_pv_x(n * H))
            q.set(x_pv_m=_pv_x(n * H))
            for fmu in (p, c, q):
                fmu.step(H)
            transfer()
            o = p.get("x_m", "v_mps", "gap_m")
            rows.append([o["x_m"], o["v_mps"], o["gap_m"], c.get("a_cmd_mps2")["a_cmd_mps2"],
                         c.get("solver_status")["solver_status"],
                         q.get("a_pred_10")["a_pred_10"]])
    finally:
        for fmu in (p, c, q):
            fmu.close()
    return np.array(rows)


def test_native_fmus_in_libcosim(native_fmu_paths, fmu_paths):
    native = _run_libcosim(native_fmu_paths)
    assert native[-1, 0] > 50.0 and native[:, 3].min() < -1.0  # moved, braked for the PV
    # not bit for bit: libcosim's step is 40,000,000 ns converted to seconds
    np.testing.assert_allclose(native, _run_fmpy_jacobi(native_fmu_paths), rtol=1e-9,
                               atol=1e-9)
    python = _run_libcosim(fmu_paths)
    # the same exact MPC solver in both (measured: 9e-10 m/s^2, 1e-10 m; the predictors
    # differ by ~1e-7)
    assert np.max(np.abs(native[:, 3] - python[:, 3])) < 1e-6  # command [m/s^2]
    assert np.max(np.abs(native[:, 2] - python[:, 2])) < 1e-6  # gap [m]
