schema: mil.scenario/1
name: cutin_r01_sv0043_pv0042_f01281
description: 'Aggressive cut-in (synthetic recording 1): PV 42 changes from lane 2 to lane 3 in front
  of SV 43 at frame 1281 (t = 4.00 s): gap 15.3 m, THW 0.50 s, TTC 5.4 s, v_rel -2.8 m/s; the recorded
  SV braked to -2.1 m/s^2. The recorded SV leaves its lane at t = 12.24 s. Extended at constant speed
  beyond the recorded track: leader after t = 8.96 s; PV after t = 11.12 s; recorded SV after t = 12.20
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 43
  pv_id: 42
  leader_id: 41
  lane_change_frame: 1281
  start_frame: 1181
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 15.34
  thw_s: 0.5007
  ttc_s: 5.4205
  v_sv_mps: 30.64
  v_rel_mps: -2.83
  lateral_speed_mps: 2.41
  min_ax_sv_mps2: -2.15
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 57.535
  v0_mps: 31.18
  a0_mps2: -0.08
  length_m: 4.77
trajectory: cutin_r01_sv0043_pv0042_f01281.csv
vehicles:
  leader:
    id: 41
    length_m: 4.44
  pv:
    id: 42
    length_m: 4.9
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.25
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
