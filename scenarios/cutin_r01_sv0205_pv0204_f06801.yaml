schema: mil.scenario/1
name: cutin_r01_sv0205_pv0204_f06801
description: 'Aggressive cut-in (synthetic recording 1): PV 204 changes from lane 3 to lane 2 in front
  of SV 205 at frame 6801 (t = 1.72 s): gap 18.4 m, THW 0.62 s, TTC 102.1 s, v_rel -0.2 m/s; the recorded
  SV braked to -1.5 m/s^2. The recorded SV leaves its lane at t = 12.68 s. Extended at constant speed
  beyond the recorded track: leader after t = 12.28 s; PV after t = 13.44 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 205
  pv_id: 204
  leader_id: 203
  lane_change_frame: 6801
  start_frame: 6758
  lane_change_time_s: 1.72
  frame_rate_hz: 25.0
cutin:
  gap_m: 18.38
  thw_s: 0.6241
  ttc_s: 102.1111
  v_sv_mps: 29.45
  v_rel_mps: -0.18
  lateral_speed_mps: 1.03
  min_ax_sv_mps2: -1.54
step_size_s: 0.04
duration_s: 13.72
controller: lstm_mpc
sv:
  x0_m: 3.105
  v0_mps: 29.38
  a0_mps2: -0.11
  length_m: 4.71
trajectory: cutin_r01_sv0205_pv0204_f06801.csv
vehicles:
  leader:
    id: 203
    length_m: 4.53
  pv:
    id: 204
    length_m: 3.94
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.31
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
