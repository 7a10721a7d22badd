schema: mil.scenario/1
name: cutin_r01_sv0130_pv0131_f03900
description: 'Aggressive cut-in (synthetic recording 1): PV 131 changes from lane 1 to lane 2 in front
  of SV 130 at frame 3900 (t = 4.00 s): gap 15.0 m, THW 0.52 s, TTC 71.4 s, v_rel -0.2 m/s; the recorded
  SV braked to -2.3 m/s^2. The recorded SV leaves its lane at t = 12.24 s. Extended at constant speed
  beyond the recorded track: leader after t = 7.28 s; PV after t = 10.52 s; recorded SV after t = 12.20
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 130
  pv_id: 131
  leader_id: 128
  lane_change_frame: 3900
  start_frame: 3800
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 15.0
  thw_s: 0.521
  ttc_s: 71.4286
  v_sv_mps: 28.79
  v_rel_mps: -0.21
  lateral_speed_mps: 1.76
  min_ax_sv_mps2: -2.34
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 85.19
  v0_mps: 28.67
  a0_mps2: -0.07
  length_m: 4.32
trajectory: cutin_r01_sv0130_pv0131_f03900.csv
vehicles:
  leader:
    id: 128
    length_m: 4.5
  pv:
    id: 131
    length_m: 4.4
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.26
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
