"""Lane changes of the traffic simulation: discretionary decisions, the lateral move, aborts.

- Decisions: a MOBIL-like incentive (Kesting, Treiber, Helbing 2007) with the European
  keep-right bias, accepted only with safe gaps: new follower THW >= 1.5 s, no braking
  beyond 1 m/s^2 required of it, and a predicted THW >= 1.35 s when the centre crosses the
  marking (the change is aborted before that otherwise).
- Lateral motion: a smooth cubic over 4-6 s (:func:`mil.synth.driver_models.hermite`).

:class:`LaneChanges` is a part of :class:`mil.synth.traffic.TrafficSim` (it works on the
simulation's state arrays ``f``, ``i``, ``b``).
"""
from __future__ import annotations

import numpy as np

from mil.synth.driver_models import hermite, hermite_rate
from mil.synth.lane_index import lookup
from mil.synth.traffic_config import DT_S


class LaneChanges:
    """Lane-change behaviour of :class:`mil.synth.traffic.TrafficSim`."""

    def _lateral(self, kc, res_k, res_v) -> None:
        cfg, f, i, b, t = self.cfg, self.f, self.i, self.b, self.t
        W = cfg.lane_width_m
        lc = np.flatnonzero(b["lc"])
        if len(lc) == 0:
            return
        # Nobody steers into the next lane while (nearly) standing: the lateral move pauses
        # below 1 m/s (else a queue in the target lane can close up beside the changer).
        f["lc_t0"][lc[f["v"][lc] < 1.0]] += DT_S
        self._hold_if_beside(lc, res_k, res_v)
        p = np.minimum(np.maximum((t - f["lc_t0"][lc]) / f["lc_T"][lc], 0.0), 1.0)
        f["y"][lc] = hermite(f["lc_y0"][lc], f["lc_vy0"][lc], f["lc_y1"][lc], f["lc_T"][lc], p)
        done = lc[p >= 1.0]
        if len(done):
            b["lc"][done] = False
            # Drivers settle before changing again (keeps the share of vehicles that change
            # lanes in the 420 m segment near real highD's 11.6 %; docs/highd.md).
            f["cooldown"][done] = t + self._cooldown_s(done)
        # Ordinary changes: abort before committing if the follower in the target lane
        # would have a THW below the guarantee when the centre crosses the marking, or the
        # gap ahead closes. Reservations count: a car changing into the same lane from the
        # other side is a follower / leader too.
        chk = lc[(p < 1.0) & ~b["lc_committed"][lc] & ~b["lc_cutin"][lc]]
        if len(chk) == 0:
            return
        y_tot = f["y"][chk] + f["wander"][chk]
        to, fr = i["lc_to"][chk], i["lc_from"][chk]
        marking = np.minimum(to, fr) * W
        remaining = np.abs(marking - y_tot)
        commit = remaining < 0.8
        b["lc_committed"][chk[commit]] = True
        test = chk[~commit]
        if len(test) == 0:
            return
        grp = i["dirn"][test] * 16 + i["lc_to"][test]
        fol = lookup(res_k, res_v, grp, f["s"][test], ahead=False, exclude=test)
        lead = lookup(res_k, res_v, grp, f["s"][test], ahead=True, exclude=test)
        own_gap = self._gap(test, lead)
        has = fol >= 0
        fj = np.where(has, fol, 0)
        gap = f["s"][test] - f["length"][test] / 2 - f["s"][fj] - f["length"][fj] / 2
        t_cross = f["lc_t0"][test] + f["lc_T"][test] / 2
        t_to = np.maximum(t_cross - t, 0.0)
        v_f = np.maximum(f["v"][fj], 3.0)  # floor: a gap of metres at standstill
        pred = gap + (f["v"][test] - f["v"][fj]) * t_to
        bad = has & ((gap < 1.3 * v_f) | (pred < cfg.min_thw_at_crossing_s * v_f))
        bad |= own_gap < np.maximum(0.5 * f["v"][test], 5.0)
        for r in test[bad]:
            pr = float(np.clip((t - f["lc_t0"][r]) / f["lc_T"][r], 0, 1))
            vy = float(hermite_rate(f["lc_y0"][r], f["lc_vy0"][r], f["lc_y1"][r],
                                     f["lc_T"][r], pr))
            f["lc_y0"][r], f["lc_vy0"][r] = f["y"][r], vy
            f["lc_y1"][r] = (i["lc_from"][r] - 0.5) * W
            f["lc_t0"][r], f["lc_T"][r] = t, 3.0
            i["lc_from"][r], i["lc_to"][r] = i["lc_to"][r], i["lc_from"][r]
            b["lc_committed"][r] = True  # returning; no further checks
            self.stats["lane_change_aborts"] += 1

    def _cooldown_s(self, done: np.ndarray) -> np.ndarray:
        """Waiting time before the next discretionary change of vehicles ``done``."""
        cfg = self.cfg
        if cfg.lc_cooldown_after_left_s is None:
            return self.rng.uniform(*cfg.lc_cooldown_s, len(done))
        left = self.i["lc_to"][done] > self.i["lc_from"][done]
        lo = np.where(left, cfg.lc_cooldown_after_left_s[0], cfg.lc_cooldown_s[0])
        hi = np.where(left, cfg.lc_cooldown_after_left_s[1], cfg.lc_cooldown_s[1])
        return self.rng.uniform(lo, hi)

    def _hold_if_beside(self, lc: np.ndarray, res_k, res_v) -> None:
        """Pause the lateral move of changers (cut-in PVs too) whose centre has not crossed
        yet while a vehicle in the target lane is beside them (bodies overlapping along the
        road, 1 m margin): a last guard against overlaps in slow, dense traffic."""
        f, i, W = self.f, self.i, self.cfg.lane_width_m
        r = lc
        if len(r) == 0:
            return
        to, fr = i["lc_to"][r], i["lc_from"][r]
        marking = np.minimum(to, fr) * W
        not_crossed = np.where(to > fr, f["y"][r] < marking, f["y"][r] > marking)
        r = r[not_crossed]
        if len(r) == 0:
            return
        grp = i["dirn"][r] * 16 + i["lc_to"][r]
        beside = np.zeros(len(r), dtype=bool)
        for ahead in (True, False):
            o = lookup(res_k, res_v, grp, f["s"][r], ahead=ahead, exclude=r)
            oj = np.where(o >= 0, o, 0)
            reach = (f["length"][r] + f["length"][oj]) / 2 + 1.0
            beside |= (o >= 0) & (np.abs(f["s"][oj] - f["s"][r]) < reach)
        f["lc_t0"][r[beside]] += DT_S

    def _lane_change_decisions(self, kc, res_k, res_v) -> None:
        cfg, f, i, b, t = self.cfg, self.f, self.i, self.b, self.t
        n = len(f["s"])
        n_l = cfg.lanes_per_direction
        # No discretionary changes in crawling traffic (below 5 m/s): a change begun there
        # and aborted could return into a gap that has closed meanwhile.
        elig = (~b["lc"] & ~b["plan"] & (f["cooldown"] <= t) & (f["lock"] <= t)
                & (f["s"] > 30.0) & (f["s"] < cfg.road_length_m - 150.0) & (f["v"] > 5.0))
        cand = np.flatnonzero(elig & (self.rng.random(n) < DT_S / 1.0))
        if len(cand) == 0:
            return
        s, grp = f["s"][cand], i["dirn"][cand] * 16
        k = kc[cand]
        a_cur = self._idm(cand, lookup(res_k, res_v, grp + k, s, True, exclude=cand))
        kl = np.minimum(k + 1, n_l)
        kr = np.maximum(k - 1, 1)
        lead_l = lookup(res_k, res_v, grp + kl, s, True, exclude=cand)
        lead_r = lookup(res_k, res_v, grp + kr, s, True, exclude=cand)
        a_l = self._idm(cand, lead_l)
        a_r = self._idm(cand, lead_r)
        truck = b["truck"][cand]
        want_l = (k < n_l) & (a_l - a_cur > np.where(truck, 0.8, cfg.lc_incentive_car_mps2)) \
            & (f["v0"][cand] - f["v"][cand] > 1.5) & (~truck | (k == 1))
        want_r = (k > 1) & (a_r > a_cur - 0.1) & (a_r > 0.0)
        target = np.where(want_l, kl, np.where(want_r, kr, 0))
        go = np.flatnonzero(target > 0)
        if len(go) == 0:
            return
        c, tk = cand[go], target[go]
        lead = np.where(want_l[go], lead_l[go], lead_r[go])
        fol = lookup(res_k, res_v, i["dirn"][c] * 16 + tk, f["s"][c], False, exclude=c)
        v = f["v"][c]
        T_lat = self.rng.uniform(*cfg.lc_duration_s, len(c))
        own_gap = self._gap(c, lead)
        ok = (own_gap >= np.maximum(cfg.min_own_thw_at_change_s * v, 10.0)) & (self._idm(c, lead) >= -1.5)
        hf = fol >= 0
        fj = np.where(hf, fol, 0)
        gap_f = f["s"][c] - f["length"][c] / 2 - f["s"][fj] - f["length"][fj] / 2
        v_f = np.maximum(f["v"][fj], 3.0)  # floor: a gap of metres at standstill
        # The follower's IDM response to the changer as its new leader.
        brake_f = self._idm(fj, c)
        pred = gap_f + (v - f["v"][fj]) * T_lat / 2
        ok &= ~hf | ((gap_f >= cfg.min_new_follower_thw_s * v_f)
                     & (brake_f >= -cfg.max_new_follower_brake_mps2)
                     & (pred >= cfg.min_thw_at_crossing_s * v_f)
                     & (f["sv_reserved"][fj] <= t))
        for r, kt, T in zip(c[ok], tk[ok], T_lat[ok], strict=True):
            self._start_lc(int(r), int(kc[r]), int(kt), float(T), cutin=False)
            self.stats["lane_changes"] += 1

    def _start_lc(self, r: int, k_from: int, k_to: int, T: float, cutin: bool) -> None:
        f, i, b, W = self.f, self.i, self.b, self.cfg.lane_width_m
        b["lc"][r], b["lc_committed"][r], b["lc_cutin"][r] = True, False, cutin
        i["lc_from"][r], i["lc_to"][r] = k_from, k_to
        f["lc_t0"][r], f["lc_T"][r] = self.t, T
        f["lc_y0"][r], f["lc_vy0"][r] = (k_from - 0.5) * W, 0.0
        f["lc_y1"][r] = (k_to - 0.5) * W
        f["y"][r] = (k_from - 0.5) * W
