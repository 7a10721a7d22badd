schema: mil.scenario/1
name: cutin_r01_sv0174_pv0172_f04800
description: 'Aggressive cut-in (synthetic recording 1): PV 172 changes from lane 2 to lane 3 in front
  of SV 174 at frame 4800 (t = 3.76 s): gap 10.9 m, THW 0.34 s, TTC 5.2 s, v_rel -2.1 m/s; the recorded
  SV braked to -2.3 m/s^2. The recorded SV leaves its lane at t = 14.28 s. Extended at constant speed
  beyond the recorded track: leader after t = 9.08 s; PV after t = 12.68 s; recorded SV after t = 14.24
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 174
  pv_id: 172
  leader_id: 168
  lane_change_frame: 4800
  start_frame: 4706
  lane_change_time_s: 3.76
  frame_rate_hz: 25.0
cutin:
  gap_m: 10.86
  thw_s: 0.3417
  ttc_s: 5.2212
  v_sv_mps: 31.78
  v_rel_mps: -2.08
  lateral_speed_mps: 1.18
  min_ax_sv_mps2: -2.32
step_size_s: 0.04
duration_s: 15.76
controller: lstm_mpc
sv:
  x0_m: 3.2
  v0_mps: 32.84
  a0_mps2: 0.17
  length_m: 4.44
trajectory: cutin_r01_sv0174_pv0172_f04800.csv
vehicles:
  leader:
    id: 168
    length_m: 3.98
  pv:
    id: 172
    length_m: 4.84
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.17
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
