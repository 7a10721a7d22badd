schema: mil.scenario/1
name: cutin_r01_sv0285_pv0282_f07865
description: 'Aggressive cut-in (synthetic recording 1): PV 282 changes from lane 2 to lane 3 in front
  of SV 285 at frame 7865 (t = 4.00 s): gap 13.7 m, THW 0.44 s, TTC 4.7 s, v_rel -2.9 m/s; the recorded
  SV braked to -2.0 m/s^2. The recorded SV leaves its lane at t = 10.72 s. Extended at constant speed
  beyond the recorded track: leader after t = 7.96 s; PV after t = 9.72 s; recorded SV after t = 10.68
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 285
  pv_id: 282
  leader_id: 283
  lane_change_frame: 7865
  start_frame: 7765
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 13.66
  thw_s: 0.4426
  ttc_s: 4.7266
  v_sv_mps: 30.86
  v_rel_mps: -2.89
  lateral_speed_mps: 2.24
  min_ax_sv_mps2: -1.97
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 106.685
  v0_mps: 29.89
  a0_mps2: 0.26
  length_m: 4.97
trajectory: cutin_r01_sv0285_pv0282_f07865.csv
vehicles:
  leader:
    id: 283
    length_m: 4.49
  pv:
    id: 282
    length_m: 4.6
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
