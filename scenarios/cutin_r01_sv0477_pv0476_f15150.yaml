schema: mil.scenario/1
name: cutin_r01_sv0477_pv0476_f15150
description: 'Aggressive cut-in (synthetic recording 1): PV 476 changes from lane 1 to lane 2 in front
  of SV 477 at frame 15150 (t = 3.08 s): gap 13.5 m, THW 0.45 s, TTC 25.0 s, v_rel -0.5 m/s; the recorded
  SV braked to -3.0 m/s^2. The recorded SV leaves its lane at t = 15.04 s. Extended at constant speed
  beyond the recorded track: leader after t = 12.60 s; PV after t = 13.80 s; recorded SV after t = 15.00
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 477
  pv_id: 476
  leader_id: 473
  lane_change_frame: 15150
  start_frame: 15073
  lane_change_time_s: 3.08
  frame_rate_hz: 25.0
cutin:
  gap_m: 13.51
  thw_s: 0.4546
  ttc_s: 25.0185
  v_sv_mps: 29.72
  v_rel_mps: -0.54
  lateral_speed_mps: 1.04
  min_ax_sv_mps2: -2.96
step_size_s: 0.04
duration_s: 15.08
controller: lstm_mpc
sv:
  x0_m: 2.53
  v0_mps: 30.39
  a0_mps2: -0.04
  length_m: 4.0
trajectory: cutin_r01_sv0477_pv0476_f15150.csv
vehicles:
  leader:
    id: 473
    length_m: 4.33
  pv:
    id: 476
    length_m: 4.85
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
