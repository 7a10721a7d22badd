schema: mil.scenario/1
name: cutin_r01_sv0379_pv0378_f11951
description: 'Aggressive cut-in (synthetic recording 1): PV 378 changes from lane 2 to lane 3 in front
  of SV 379 at frame 11951 (t = 4.00 s): gap 16.9 m, THW 0.55 s, TTC 5.6 s, v_rel -3.0 m/s; the recorded
  SV braked to -3.0 m/s^2. The recorded SV leaves its lane at t = 13.60 s. Extended at constant speed
  beyond the recorded track: leader after t = 8.28 s; PV after t = 12.08 s; recorded SV after t = 13.56
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 379
  pv_id: 378
  leader_id: 377
  lane_change_frame: 11951
  start_frame: 11851
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 16.91
  thw_s: 0.5481
  ttc_s: 5.6179
  v_sv_mps: 30.85
  v_rel_mps: -3.01
  lateral_speed_mps: 0.9
  min_ax_sv_mps2: -3.05
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 25.86
  v0_mps: 30.24
  a0_mps2: 0.48
  length_m: 5.02
trajectory: cutin_r01_sv0379_pv0378_f11951.csv
vehicles:
  leader:
    id: 377
    length_m: 4.15
  pv:
    id: 378
    length_m: 4.51
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.27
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
