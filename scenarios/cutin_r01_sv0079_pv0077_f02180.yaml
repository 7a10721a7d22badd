schema: mil.scenario/1
name: cutin_r01_sv0079_pv0077_f02180
description: 'Aggressive cut-in (synthetic recording 1): PV 77 changes from lane 2 to lane 1 in front
  of SV 79 at frame 2180 (t = 4.00 s): gap 25.8 m, THW 0.84 s, TTC 21.0 s, v_rel -1.2 m/s; the recorded
  SV braked to -2.1 m/s^2. The recorded SV leaves its lane at t = 12.56 s. Extended at constant speed
  beyond the recorded track: leader after t = 4.92 s; PV after t = 10.80 s; recorded SV after t = 12.52
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 79
  pv_id: 77
  leader_id: 73
  lane_change_frame: 2180
  start_frame: 2080
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 25.8
  thw_s: 0.844
  ttc_s: 20.9756
  v_sv_mps: 30.57
  v_rel_mps: -1.23
  lateral_speed_mps: 2.36
  min_ax_sv_mps2: -2.06
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 53.08
  v0_mps: 31.06
  a0_mps2: 0.04
  length_m: 4.88
trajectory: cutin_r01_sv0079_pv0077_f02180.csv
vehicles:
  leader:
    id: 73
    length_m: 4.91
  pv:
    id: 77
    length_m: 4.18
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.42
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
