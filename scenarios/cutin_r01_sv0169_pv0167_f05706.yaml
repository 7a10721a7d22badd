schema: mil.scenario/1
name: cutin_r01_sv0169_pv0167_f05706
description: 'Aggressive cut-in (synthetic recording 1): PV 167 changes from lane 2 to lane 3 in front
  of SV 169 at frame 5706 (t = 2.68 s): gap 12.9 m, THW 0.44 s, TTC 7.9 s, v_rel -1.6 m/s; the recorded
  SV braked to -5.5 m/s^2. The SV had no leader before the cut-in. Extended at constant speed beyond the
  recorded track: PV after t = 13.44 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 169
  pv_id: 167
  leader_id: 0
  lane_change_frame: 5706
  start_frame: 5639
  lane_change_time_s: 2.68
  frame_rate_hz: 25.0
cutin:
  gap_m: 12.94
  thw_s: 0.4403
  ttc_s: 7.8902
  v_sv_mps: 29.39
  v_rel_mps: -1.64
  lateral_speed_mps: 0.9
  min_ax_sv_mps2: -5.47
step_size_s: 0.04
duration_s: 14.68
controller: lstm_mpc
sv:
  x0_m: 3.65
  v0_mps: 29.86
  a0_mps2: -0.09
  length_m: 4.96
trajectory: cutin_r01_sv0169_pv0167_f05706.csv
vehicles:
  leader: null
  pv:
    id: 167
    length_m: 4.12
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.22
  time_gap_recovery_s:
    threshold: 10.0
    time_gap_s: 0.8
  max_decel_mps2:
    threshold: 3.5
  max_accel_mps2:
    threshold: 2.0
  max_jerk_mps3:
    threshold: 5.0
    window_s: 1.0
  human_rmse_mps2:
    threshold: 1.0
  un_r157_avoidable: {}
