schema: mil.scenario/1
name: cutin_r01_sv0315_pv0312_f10230
description: 'Aggressive cut-in (synthetic recording 1): PV 312 changes from lane 2 to lane 3 in front
  of SV 315 at frame 10230 (t = 4.00 s): gap 20.8 m, THW 0.68 s, TTC 6.0 s, v_rel -3.5 m/s; the recorded
  SV braked to -2.2 m/s^2. The recorded SV leaves its lane at t = 12.12 s. Extended at constant speed
  beyond the recorded track: leader after t = 7.60 s; PV after t = 10.76 s; recorded SV after t = 12.08
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 315
  pv_id: 312
  leader_id: 311
  lane_change_frame: 10230
  start_frame: 10130
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 20.85
  thw_s: 0.6796
  ttc_s: 6.026
  v_sv_mps: 30.68
  v_rel_mps: -3.46
  lateral_speed_mps: 1.05
  min_ax_sv_mps2: -2.21
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 69.345
  v0_mps: 30.33
  a0_mps2: 0.09
  length_m: 4.25
trajectory: cutin_r01_sv0315_pv0312_f10230.csv
vehicles:
  leader:
    id: 311
    length_m: 4.87
  pv:
    id: 312
    length_m: 4.18
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.33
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
