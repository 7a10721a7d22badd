schema: mil.scenario/1
name: cutin_r01_sv0785_pv0782_f21412
description: 'Aggressive cut-in (synthetic recording 1): PV 782 changes from lane 3 to lane 2 in front
  of SV 785 at frame 21412 (t = 4.00 s): gap 7.7 m, THW 0.27 s, TTC 3.8 s, v_rel -2.0 m/s; the recorded
  SV braked to -2.1 m/s^2. The recorded SV leaves its lane at t = 12.12 s. Extended at constant speed
  beyond the recorded track: leader after t = 8.32 s; PV after t = 12.92 s; recorded SV after t = 14.36
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 785
  pv_id: 782
  leader_id: 779
  lane_change_frame: 21412
  start_frame: 21312
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 7.72
  thw_s: 0.2692
  ttc_s: 3.8408
  v_sv_mps: 28.68
  v_rel_mps: -2.01
  lateral_speed_mps: 1.5
  min_ax_sv_mps2: -2.07
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 33.15
  v0_mps: 28.82
  a0_mps2: -0.16
  length_m: 5.02
trajectory: cutin_r01_sv0785_pv0782_f21412.csv
vehicles:
  leader:
    id: 779
    length_m: 4.69
  pv:
    id: 782
    length_m: 4.34
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.13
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
