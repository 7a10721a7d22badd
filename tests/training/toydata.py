"""A tiny car-following toy in the extraction output format (tests only, not training data).

Each event: the PV appears in the SV's lane at k = 0 with a small gap; the SV reacts after
a driver delay with an IDM-like deceleration through a first-order lag. Learnable, cheap,
and in exactly the columns of docs/contracts.md "Extraction output".
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

DT_S = 0.04


def make_toy_data(out_dir: Path, n_events: int = 24, seed: int = 0, before: int = 40,
                  after: int = 40, recordings: int = 3) -> Path:
    rng = np.random.default_rng(seed)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows, events = [], []
    n = before + after + 1
    for e in range(n_events):
        rec = 1 + e % recordings
        v_sv, v_pv = rng.uniform(22, 32), 0.0
        v_pv = v_sv + rng.uniform(-5, 1)
        gap0 = rng.uniform(6, 25)
        len_sv, len_pv = 4.5, 4.3
        x_sv = 100.0
        x_pv = x_sv + len_sv / 2 + len_pv / 2 + gap0 - v_pv * before * DT_S + v_sv * before * DT_S
        a_sv, a_pv = 0.0, rng.uniform(-0.5, 0.3)
        delay = int(rng.integers(8, 16))
        hist = []
        for i in range(n):
            k = i - before
            d = x_pv - len_pv / 2 - (x_sv + len_sv / 2)
            hist.append((k, x_sv, x_pv, v_sv, v_pv, d, a_sv, a_pv, int(k >= 0)))
            if k >= delay - 0 and k >= 0:
                s_star = 2.0 + v_sv * 1.2 + v_sv * (v_sv - v_pv) / (2 * np.sqrt(1.5 * 2.0))
                a_des = 1.5 * (1 - (v_sv / 33.0) ** 4 - (max(s_star, 0) / max(d, 0.5)) ** 2)
                a_des = float(np.clip(a_des, -6, 1.5))
            else:
                a_des = 0.2 * np.sin(0.3 * i + e)
            a_sv += (a_des - a_sv) * DT_S / 0.3 + rng.normal(0, 0.02)
            v_sv = max(v_sv + a_sv * DT_S, 0.0)
            x_sv += v_sv * DT_S
            v_pv = max(v_pv + a_pv * DT_S, 0.0)
            x_pv += v_pv * DT_S
        event_id = f"r{rec:02d}_sv{e + 1:04d}_pv{e + 500:04d}_f{1000 + 100 * e:05d}"
        lc_frame = 1000 + 100 * e
        for (k, xs, xp, vs, vp, d, a, ap, inl) in hist:
            rows.append({"event_id": event_id, "recording_id": rec, "frame": lc_frame + k,
                         "k": k, "x_sv_m": xs, "x_pv_m": xp, "v_sv_mps": vs, "v_pv_mps": vp,
                         "d_m": d, "a_sv_mps2": a, "v_rel_mps": vp - vs, "a_pv_mps2": ap,
                         "pv_in_lane": inl, "len_sv_m": len_sv, "len_pv_m": len_pv})
        events.append({"event_id": event_id, "recording_id": rec, "sv_id": e + 1,
                       "pv_id": e + 500, "lane_change_frame": lc_frame, "leader_id": 0,
                       "gap_at_cutin_m": gap0, "thw_at_cutin_s": gap0 / v_sv,
                       "ttc_at_cutin_s": np.inf, "v_sv_mps": hist[before][3],
                       "v_rel_mps": hist[before][4] - hist[before][3],
                       "min_ax_sv_mps2": min(h[6] for h in hist),
                       "lateral_speed_mps": 1.0, "split_key": f"r{rec:02d}_sv{e + 1:04d}"})
    pd.DataFrame(events).to_csv(out_dir / "events.csv", index=False)
    pd.DataFrame(rows).to_csv(out_dir / "features.csv", index=False)
    return out_dir
