schema: mil.scenario/1
name: cutin_r01_sv0041_pv0038_f01201
description: 'Aggressive cut-in (synthetic recording 1): PV 38 changes from lane 2 to lane 3 in front
  of SV 41 at frame 1201 (t = 4.00 s): gap 25.1 m, THW 0.82 s, TTC 12.1 s, v_rel -2.1 m/s; the recorded
  SV braked to -1.2 m/s^2. The recorded SV leaves its lane at t = 11.84 s. Extended at constant speed
  beyond the recorded track: leader after t = 4.16 s; PV after t = 10.80 s; recorded SV after t = 12.16
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 41
  pv_id: 38
  leader_id: 34
  lane_change_frame: 1201
  start_frame: 1101
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 25.07
  thw_s: 0.8244
  ttc_s: 12.1111
  v_sv_mps: 30.41
  v_rel_mps: -2.07
  lateral_speed_mps: 1.25
  min_ax_sv_mps2: -1.17
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 62.52
  v0_mps: 29.44
  a0_mps2: 0.15
  length_m: 4.44
trajectory: cutin_r01_sv0041_pv0038_f01201.csv
vehicles:
  leader:
    id: 34
    length_m: 4.46
  pv:
    id: 38
    length_m: 5.02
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
