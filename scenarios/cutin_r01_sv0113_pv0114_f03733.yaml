schema: mil.scenario/1
name: cutin_r01_sv0113_pv0114_f03733
description: 'Aggressive cut-in (synthetic recording 1): PV 114 changes from lane 2 to lane 1 in front
  of SV 113 at frame 3733 (t = 4.00 s): gap 20.1 m, THW 0.71 s, TTC inf s, v_rel +1.3 m/s; the recorded
  SV braked to -3.0 m/s^2. The recorded SV leaves its lane at t = 11.80 s. Extended at constant speed
  beyond the recorded track: leader after t = 4.92 s; PV after t = 9.72 s; recorded SV after t = 11.76
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 113
  pv_id: 114
  leader_id: 106
  lane_change_frame: 3733
  start_frame: 3633
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 20.05
  thw_s: 0.7052
  ttc_s: .inf
  v_sv_mps: 28.43
  v_rel_mps: 1.31
  lateral_speed_mps: 2.55
  min_ax_sv_mps2: -2.95
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 102.365
  v0_mps: 29.4
  a0_mps2: 0.05
  length_m: 4.77
trajectory: cutin_r01_sv0113_pv0114_f03733.csv
vehicles:
  leader:
    id: 106
    length_m: 18.17
  pv:
    id: 114
    length_m: 4.43
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.35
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
