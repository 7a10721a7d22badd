schema: mil.scenario/1
name: cutin_r01_sv0035_pv0034_f00997
description: 'Aggressive cut-in (synthetic recording 1): PV 34 changes from lane 3 to lane 2 in front
  of SV 35 at frame 997 (t = 2.80 s): gap 24.2 m, THW 0.81 s, TTC 6.3 s, v_rel -3.9 m/s; the recorded
  SV braked to -2.2 m/s^2. The recorded SV leaves its lane at t = 11.20 s. Extended at constant speed
  beyond the recorded track: leader after t = 8.92 s; PV after t = 12.88 s; recorded SV after t = 14.56
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 35
  pv_id: 34
  leader_id: 32
  lane_change_frame: 997
  start_frame: 927
  lane_change_time_s: 2.8
  frame_rate_hz: 25.0
cutin:
  gap_m: 24.23
  thw_s: 0.8053
  ttc_s: 6.2772
  v_sv_mps: 30.09
  v_rel_mps: -3.86
  lateral_speed_mps: 1.26
  min_ax_sv_mps2: -2.22
step_size_s: 0.04
duration_s: 14.8
controller: lstm_mpc
sv:
  x0_m: 3.135
  v0_mps: 30.48
  a0_mps2: 0.0
  length_m: 4.05
trajectory: cutin_r01_sv0035_pv0034_f00997.csv
vehicles:
  leader:
    id: 32
    length_m: 4.82
  pv:
    id: 34
    length_m: 4.46
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.4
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
