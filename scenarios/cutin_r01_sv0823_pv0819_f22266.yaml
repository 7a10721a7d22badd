schema: mil.scenario/1
name: cutin_r01_sv0823_pv0819_f22266
description: 'Aggressive cut-in (synthetic recording 1): PV 819 changes from lane 2 to lane 3 in front
  of SV 823 at frame 22266 (t = 4.00 s): gap 24.0 m, THW 0.83 s, TTC 11.3 s, v_rel -2.1 m/s; the recorded
  SV braked to -1.6 m/s^2. The recorded SV leaves its lane at t = 11.60 s. Extended at constant speed
  beyond the recorded track: leader after t = 8.60 s; PV after t = 10.04 s; recorded SV after t = 11.56
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 823
  pv_id: 819
  leader_id: 818
  lane_change_frame: 22266
  start_frame: 22166
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 23.99
  thw_s: 0.8324
  ttc_s: 11.2629
  v_sv_mps: 28.82
  v_rel_mps: -2.13
  lateral_speed_mps: 2.25
  min_ax_sv_mps2: -1.59
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 100.85
  v0_mps: 29.42
  a0_mps2: -0.39
  length_m: 4.12
trajectory: cutin_r01_sv0823_pv0819_f22266.csv
vehicles:
  leader:
    id: 818
    length_m: 4.99
  pv:
    id: 819
    length_m: 4.87
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.41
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
