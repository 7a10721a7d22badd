schema: mil.scenario/1
name: cutin_r01_sv0696_pv0695_f21939
description: 'Aggressive cut-in (synthetic recording 1): PV 695 changes from lane 2 to lane 3 in front
  of SV 696 at frame 21939 (t = 4.00 s): gap 11.0 m, THW 0.42 s, TTC 52.6 s, v_rel -0.2 m/s; the recorded
  SV braked to -3.0 m/s^2. The recorded SV leaves its lane at t = 11.56 s. Extended at constant speed
  beyond the recorded track: leader after t = 4.48 s; PV after t = 13.52 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 696
  pv_id: 695
  leader_id: 688
  lane_change_frame: 21939
  start_frame: 21839
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 11.04
  thw_s: 0.4245
  ttc_s: 52.5714
  v_sv_mps: 26.01
  v_rel_mps: -0.21
  lateral_speed_mps: 1.56
  min_ax_sv_mps2: -2.97
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 18.285
  v0_mps: 25.92
  a0_mps2: 0.09
  length_m: 4.33
trajectory: cutin_r01_sv0696_pv0695_f21939.csv
vehicles:
  leader:
    id: 688
    length_m: 4.36
  pv:
    id: 695
    length_m: 4.08
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.21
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
