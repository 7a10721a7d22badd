"""Car-following windows: one preceding vehicle, one lane, fixed length, reproducible."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from mil import highd
from mil.cutins.following import car_following_windows

FIXTURE = Path(__file__).parent / "fixtures" / "highd"


def test_windows_follow_one_leader_in_one_lane():
    rec = highd.read_recording(FIXTURE, 1, cache=False)
    ev, ft = car_following_windows(rec, per_recording=50, window_frames=101, seed=1)
    assert len(ev) >= 4 and ev.event_id.str.startswith("cf_").all()
    t = rec.tracks.set_index(["id", "frame"])
    for e in ev.itertuples():
        rows = ft[ft.event_id == e.event_id]
        assert len(rows) == 101 and rows.k.min() == -50 and rows.k.max() == 50
        sv = t.loc[[(e.sv_id, f) for f in rows.frame]]
        assert (sv.preceding_id == e.pv_id).all() and sv.lane.nunique() == 1
        np.testing.assert_allclose(rows.d_m.to_numpy(), sv.dhw_m.to_numpy(), atol=0.03)
        assert e.split_key == f"r01_sv{e.sv_id:04d}"
    again, _ = car_following_windows(rec, per_recording=50, window_frames=101, seed=1)
    assert again.event_id.tolist() == ev.event_id.tolist()
    few, _ = car_following_windows(rec, per_recording=2, window_frames=101, seed=1)
    assert len(few) == 2
