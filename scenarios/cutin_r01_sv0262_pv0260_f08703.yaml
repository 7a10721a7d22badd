schema: mil.scenario/1
name: cutin_r01_sv0262_pv0260_f08703
description: 'Aggressive cut-in (synthetic recording 1): PV 260 changes from lane 3 to lane 2 in front
  of SV 262 at frame 8703 (t = 4.00 s): gap 9.1 m, THW 0.29 s, TTC 3.6 s, v_rel -2.5 m/s; the recorded
  SV braked to -2.1 m/s^2. The recorded SV leaves its lane at t = 12.04 s. Extended at constant speed
  beyond the recorded track: leader after t = 7.56 s; PV after t = 11.12 s; recorded SV after t = 12.00
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 262
  pv_id: 260
  leader_id: 257
  lane_change_frame: 8703
  start_frame: 8603
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 9.07
  thw_s: 0.2855
  ttc_s: 3.6135
  v_sv_mps: 31.77
  v_rel_mps: -2.51
  lateral_speed_mps: 1.22
  min_ax_sv_mps2: -2.14
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 63.335
  v0_mps: 30.37
  a0_mps2: 0.69
  length_m: 4.73
trajectory: cutin_r01_sv0262_pv0260_f08703.csv
vehicles:
  leader:
    id: 257
    length_m: 4.59
  pv:
    id: 260
    length_m: 4.29
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.14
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
