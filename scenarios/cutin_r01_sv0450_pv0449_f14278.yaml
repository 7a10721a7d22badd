schema: mil.scenario/1
name: cutin_r01_sv0450_pv0449_f14278
description: 'Aggressive cut-in (synthetic recording 1): PV 449 changes from lane 3 to lane 2 in front
  of SV 450 at frame 14278 (t = 4.00 s): gap 21.3 m, THW 0.75 s, TTC 45.4 s, v_rel -0.5 m/s; the recorded
  SV braked to -1.1 m/s^2. The recorded SV leaves its lane at t = 9.68 s. Extended at constant speed beyond
  the recorded track: leader after t = 7.40 s; PV after t = 8.44 s; recorded SV after t = 9.64 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 450
  pv_id: 449
  leader_id: 448
  lane_change_frame: 14278
  start_frame: 14178
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 21.32
  thw_s: 0.7462
  ttc_s: 45.3617
  v_sv_mps: 28.57
  v_rel_mps: -0.47
  lateral_speed_mps: 1.55
  min_ax_sv_mps2: -1.13
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 147.545
  v0_mps: 28.36
  a0_mps2: 0.0
  length_m: 4.49
trajectory: cutin_r01_sv0450_pv0449_f14278.csv
vehicles:
  leader:
    id: 448
    length_m: 5.05
  pv:
    id: 449
    length_m: 4.52
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.37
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
