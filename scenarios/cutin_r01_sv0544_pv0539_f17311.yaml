schema: mil.scenario/1
name: cutin_r01_sv0544_pv0539_f17311
description: 'Aggressive cut-in (synthetic recording 1): PV 539 changes from lane 2 to lane 3 in front
  of SV 544 at frame 17311 (t = 4.00 s): gap 26.7 m, THW 0.81 s, TTC 6.9 s, v_rel -3.8 m/s; the recorded
  SV braked to -2.0 m/s^2. The recorded SV leaves its lane at t = 10.04 s. Extended at constant speed
  beyond the recorded track: leader after t = 5.28 s; PV after t = 8.68 s; recorded SV after t = 10.00
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 544
  pv_id: 539
  leader_id: 537
  lane_change_frame: 17311
  start_frame: 17211
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 26.65
  thw_s: 0.8081
  ttc_s: 6.9221
  v_sv_mps: 32.98
  v_rel_mps: -3.85
  lateral_speed_mps: 0.93
  min_ax_sv_mps2: -2.04
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 111.755
  v0_mps: 33.23
  a0_mps2: 0.09
  length_m: 4.83
trajectory: cutin_r01_sv0544_pv0539_f17311.csv
vehicles:
  leader:
    id: 537
    length_m: 4.65
  pv:
    id: 539
    length_m: 4.91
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
