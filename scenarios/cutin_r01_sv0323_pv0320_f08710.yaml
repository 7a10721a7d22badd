schema: mil.scenario/1
name: cutin_r01_sv0323_pv0320_f08710
description: 'Aggressive cut-in (synthetic recording 1): PV 320 changes from lane 3 to lane 2 in front
  of SV 323 at frame 8710 (t = 4.00 s): gap 7.3 m, THW 0.26 s, TTC 14.0 s, v_rel -0.5 m/s; the recorded
  SV braked to -1.9 m/s^2. The recorded SV leaves its lane at t = 13.28 s. Extended at constant speed
  beyond the recorded track: leader after t = 9.76 s; PV after t = 11.64 s; recorded SV after t = 13.24
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 323
  pv_id: 320
  leader_id: 317
  lane_change_frame: 8710
  start_frame: 8610
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 7.26
  thw_s: 0.2571
  ttc_s: 13.9615
  v_sv_mps: 28.24
  v_rel_mps: -0.52
  lateral_speed_mps: 1.27
  min_ax_sv_mps2: -1.87
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 64.62
  v0_mps: 28.39
  a0_mps2: -0.22
  length_m: 5.04
trajectory: cutin_r01_sv0323_pv0320_f08710.csv
vehicles:
  leader:
    id: 317
    length_m: 4.36
  pv:
    id: 320
    length_m: 5.11
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.12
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
