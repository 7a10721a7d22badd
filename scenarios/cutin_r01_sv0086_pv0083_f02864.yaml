schema: mil.scenario/1
name: cutin_r01_sv0086_pv0083_f02864
description: 'Aggressive cut-in (synthetic recording 1): PV 83 changes from lane 2 to lane 3 in front
  of SV 86 at frame 2864 (t = 3.64 s): gap 20.8 m, THW 0.61 s, TTC 16.1 s, v_rel -1.3 m/s; the recorded
  SV braked to -2.6 m/s^2. The recorded SV leaves its lane at t = 12.88 s. Extended at constant speed
  beyond the recorded track: leader after t = 6.48 s; PV after t = 11.56 s; recorded SV after t = 12.84
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 86
  pv_id: 83
  leader_id: 78
  lane_change_frame: 2864
  start_frame: 2773
  lane_change_time_s: 3.64
  frame_rate_hz: 25.0
cutin:
  gap_m: 20.79
  thw_s: 0.6136
  ttc_s: 16.1163
  v_sv_mps: 33.88
  v_rel_mps: -1.29
  lateral_speed_mps: 0.88
  min_ax_sv_mps2: -2.65
step_size_s: 0.04
duration_s: 15.64
controller: lstm_mpc
sv:
  x0_m: 3.06
  v0_mps: 34.71
  a0_mps2: -0.11
  length_m: 5.04
trajectory: cutin_r01_sv0086_pv0083_f02864.csv
vehicles:
  leader:
    id: 78
    length_m: 4.8
  pv:
    id: 83
    length_m: 4.02
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.3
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
