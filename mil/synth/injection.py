"""Injected aggressive cut-ins of the traffic simulation.

A car in an adjacent lane steers longitudinally (minimum-effort two-point guidance) to
reach a drawn THW and relative speed to the subject vehicle (SV) at the moment its centre
crosses the marking, then changes lanes with a drawn peak lateral speed. Attempts come at
a controlled rate (jittered regular times); a plan that cannot be kept is cancelled and
the attempt retried with another pair.

:class:`CutinInjection` is a part of :class:`mil.synth.traffic.TrafficSim` (it works on
the simulation's state arrays ``f``, ``i``, ``b``).
"""
from __future__ import annotations

import numpy as np

from mil.synth.driver_models import eidm_accel
from mil.synth.lane_index import lookup
from mil.synth.traffic_config import CutinPlan


class CutinInjection:
    """Cut-in injection of :class:`mil.synth.traffic.TrafficSim`."""

    def _cutins(self, kc, res_k, res_v) -> None:
        cfg, f, i, b, t = self.cfg, self.f, self.i, self.b, self.t
        # Start the lateral move of planned PVs.
        for r in np.flatnonzero(b["plan"] & ~b["lc"]):
            if t >= f["plan_latstart"][r]:
                c = self.cutins[int(i["plan_idx"][r])]
                sv_rows = np.flatnonzero(i["uid"] == i["plan_sv"][r])
                if len(sv_rows) == 0:
                    self._end_plan(int(r), "SV left")
                    continue
                self._start_lc(int(r), int(kc[r]), int(kc[sv_rows[0]]), float(f["plan_latT"][r]),
                               cutin=True)
                c.started_lateral = True
                self.stats["cutins_started"] += 1
        if t < 0 or cfg.cutins_per_h <= 0:
            return
        # Jittered regular attempt times (so the count per recording is close to the rate,
        # unlike Poisson); each attempt retries for up to 60 s until a pair fits.
        while self.next_cutin_t <= t:
            self.cutin_due.append(self.next_cutin_t)
            self.next_cutin_t += 3600.0 / cfg.cutins_per_h * float(self.rng.uniform(0.5, 1.5))
        if not self.cutin_due or self.step_no % 5:
            return
        q = self.cutin_due[0]
        if t - q > 60.0 or t > cfg.duration_s - 8.0:
            self.cutin_due.pop(0)
            return
        self.stats["cutin_attempts"] += 1
        if self._try_inject(kc, res_k, res_v):
            self.cutin_due.pop(0)

    def _try_inject(self, kc, res_k, res_v) -> bool:
        cfg, f, i, b, t, rng = self.cfg, self.f, self.i, self.b, self.t, self.rng
        W, n_l = cfg.lane_width_m, cfg.lanes_per_direction
        x0, x1 = cfg.upstream_m, cfg.upstream_m + cfg.observed_length_m
        busy = b["lc"] | b["plan"] | (f["lock"] > t) | (f["sv_reserved"] > t)
        sv_ok = ~busy if cfg.cutin_sv_trucks else ~busy & ~b["truck"]
        sv_cand = np.flatnonzero(sv_ok & (f["s"] > x0 - 300) & (f["s"] < x1))
        rng.shuffle(sv_cand)
        for sv in sv_cand[:12]:
            v_sv, s_sv = f["v"][sv], f["s"][sv]
            if v_sv < cfg.cutin_min_speed_mps:
                continue
            lat_speed = rng.uniform(*cfg.cutin_lateral_speed_mps)
            T_lat = 1.5 * W / lat_speed  # cubic profile: peak lateral speed 1.5 W / T
            thw, dv = self._draw_thw_dv(sv)
            if thw is None:
                continue
            k_sv = int(kc[sv])
            lanes = [k for k in (k_sv - 1, k_sv + 1) if 1 <= k <= n_l]
            grp = i["dirn"][sv] * 16
            lead = lookup(res_k, res_v, np.array([grp + k_sv]), np.array([s_sv]), True,
                                exclude=np.array([sv]))[0]
            if lead >= 0:
                room = self._gap(np.array([sv]), np.array([lead]))[0]
                if room < thw * v_sv + 5.2 + max(12.0, 0.6 * v_sv):
                    continue
            for k_pv in rng.permutation(lanes):
                pv_c = np.flatnonzero(~busy & ~b["truck"] & (i["dirn"] == i["dirn"][sv])
                                      & (kc == k_pv) & (np.abs(f["s"] - s_sv) < 120.0))
                for pv in rng.permutation(pv_c):
                    plan = self._feasible(sv, pv, thw, dv, T_lat, x0, x1)
                    if plan is None:
                        continue
                    t_cross = plan
                    idx = len(self.cutins)
                    self.cutins.append(CutinPlan(int(i["uid"][sv]), int(i["uid"][pv]),
                                                 int(i["dirn"][sv]), thw, dv, lat_speed,
                                                 t_cross))
                    b["plan"][pv] = True
                    # The PV's driver goes for the gap: no desired-speed cap meanwhile.
                    f["v0"][pv] = max(f["v0"][pv], f["v"][pv] + 5.0, f["v"][sv] + dv + 5.0)
                    f["T"][pv] = min(f["T"][pv], 0.6)  # and accepts short gaps ahead
                    i["plan_sv"][pv], i["plan_idx"][pv] = i["uid"][sv], idx
                    f["plan_thw"][pv], f["plan_dv"][pv] = thw, dv
                    f["plan_tcross"][pv] = t_cross
                    f["plan_latstart"][pv] = t_cross - T_lat / 2
                    f["plan_latT"][pv] = T_lat
                    f["lock"][pv] = t_cross + 8.0
                    f["lock"][sv] = t_cross + 5.0
                    f["sv_reserved"][sv] = t_cross + 1.0
                    return True
        return False

    def _draw_thw_dv(self, sv: int) -> tuple[float | None, float]:
        """THW and relative speed at the crossing such that the SV must brake clearly.

        Rejection sampling: the SV's car-following response (the same model that drives
        it) to the PV at that state is a deceleration of at least 1.5 m/s^2, and the TTC is at least 2 s (a cut-in a
        competent driver can still handle; UN R157 treats shorter ones as unavoidable).
        """
        cfg, f, rng = self.cfg, self.f, self.rng
        v, v0, a, b = f["v"][sv], f["v0"][sv], f["amax"][sv], f["b"][sv]
        T, s0 = f["T"][sv], f["s0"][sv]
        for _ in range(30):
            thw = rng.uniform(*cfg.cutin_thw_s)
            dv = rng.uniform(*cfg.cutin_rel_speed_mps)
            gap = thw * v
            if dv < 0 and gap / -dv < 2.0:
                continue
            acc = float(eidm_accel(v, v0, T, a, b, s0, gap, v + dv, 0.0, True,
                                   improved=cfg.improved_idm))
            if acc <= -1.5:
                return thw, dv
        return None, 0.0

    def _feasible(self, sv, pv, thw, dv, T_lat, x0, x1) -> float | None:
        """Crossing time of a feasible plan (bounded effort, SV observed), else None."""
        f, t = self.f, self.t
        v_sv, L_sv = f["v"][sv], f["length"][sv]
        g0 = f["s"][pv] - f["length"][pv] / 2 - f["s"][sv] - L_sv / 2
        r0 = f["v"][pv] - v_sv
        v_end = v_sv + dv
        if v_end > f["v0"][pv] + 4.0 or v_end < self.cfg.cutin_min_speed_mps:
            return None
        lead = self._pv_leader(pv)
        for T_prep in (2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0):
            tau = T_prep + T_lat / 2
            if lead >= 0:
                # The PV's current leader must stay clear of where the plan takes the PV.
                s_pv_end = f["s"][sv] + v_sv * tau + L_sv / 2 + thw * v_sv + f["length"][pv] / 2
                s_lead_end = f["s"][lead] + f["v"][lead] * tau - f["length"][lead] / 2
                if s_lead_end - s_pv_end - f["length"][pv] / 2 < max(0.6 * v_end, 8.0):
                    continue
            # SV inside the segment from 3 s before to 4.5 s after the crossing (the
            # guarantee is 2 s / 3 s; the margin absorbs speed changes meanwhile).
            s_cross = f["s"][sv] + v_sv * tau
            if s_cross - v_sv * 3.0 - L_sv / 2 < x0 + 3.0:
                continue
            if s_cross + v_sv * 4.5 + L_sv / 2 > x1 - 3.0:
                return None
            g_star = thw * v_sv
            dg, dr = g_star - g0 - r0 * tau, dv - r0
            c1 = 6 * dg / tau ** 2 - 2 * dr / tau
            c2 = (6 * dr * tau - 12 * dg) / tau ** 3
            if max(abs(c1), abs(c1 + c2 * tau)) <= 1.8:
                return t + tau
        return None

    def _pv_leader(self, pv: int) -> int:
        """Nearest vehicle ahead of ``pv`` whose centre is in the PV's lane (-1: none)."""
        f, i = self.f, self.i
        W = self.cfg.lane_width_m
        lane = np.floor((f["y"] + f["wander"]) / W)
        ahead = np.flatnonzero((i["dirn"] == i["dirn"][pv]) & (lane == lane[pv])
                               & (f["s"] > f["s"][pv]))
        return int(ahead[np.argmin(f["s"][ahead])]) if len(ahead) else -1

    def _plan_accel(self, pv: np.ndarray, a_idm: np.ndarray) -> np.ndarray:
        """Two-point guidance of each cut-in PV to its target THW and relative speed."""
        f, i, t = self.f, self.i, self.t
        uid_to_row = {int(u): r for r, u in enumerate(i["uid"])}
        out = np.empty(len(pv))
        for k, r in enumerate(pv):
            sv = uid_to_row.get(int(i["plan_sv"][r]))
            if sv is None:
                self._end_plan(r, "SV left")
                out[k] = a_idm[k]
                continue
            tau = f["plan_tcross"][r] - t
            g = f["s"][r] - f["length"][r] / 2 - f["s"][sv] - f["length"][sv] / 2
            rel = f["v"][r] - f["v"][sv]
            g_star = f["plan_thw"][r] * f["v"][sv]
            dv_star = f["plan_dv"][r]
            if tau > 0.4:
                u = 6 * (g_star - g - rel * tau) / tau ** 2 - 2 * (dv_star - rel) / tau
            else:
                u = 2.0 * (dv_star - rel)
            a_plan = float(np.clip(f["a"][sv] + u, -3.5, 2.5))
            if a_idm[k] < a_plan - 1.0 and not self.b["lc"][r]:
                # Its own leader blocks the plan before the lateral move: give up.
                self._end_plan(r, "blocked by the PV's leader")
                out[k] = a_idm[k]
                continue
            out[k] = min(a_plan, a_idm[k])
            if tau <= 0:
                self._end_plan(r, "")
        return out

    def _end_plan(self, r: int, reason: str) -> None:
        c = self.cutins[int(self.i["plan_idx"][r])]
        if reason and not c.started_lateral:
            c.aborted = reason
            self.stats["cutins_cancelled"] += 1
            self.cutin_due.insert(0, self.t)  # try again with another pair: keep the rate
        self.b["plan"][r] = False
        self.abuf[r, :] = self.f["a"][r]
