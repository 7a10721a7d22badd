schema: mil.scenario/1
name: cutin_r01_sv0526_pv0524_f16706
description: 'Aggressive cut-in (synthetic recording 1): PV 524 changes from lane 3 to lane 2 in front
  of SV 526 at frame 16706 (t = 4.00 s): gap 8.8 m, THW 0.27 s, TTC 2.8 s, v_rel -3.2 m/s; the recorded
  SV braked to -4.3 m/s^2. The recorded SV leaves its lane at t = 11.80 s. Extended at constant speed
  beyond the recorded track: leader after t = 7.08 s; PV after t = 10.40 s; recorded SV after t = 11.76
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 526
  pv_id: 524
  leader_id: 522
  lane_change_frame: 16706
  start_frame: 16606
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 8.75
  thw_s: 0.2736
  ttc_s: 2.769
  v_sv_mps: 31.98
  v_rel_mps: -3.16
  lateral_speed_mps: 0.96
  min_ax_sv_mps2: -4.35
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 87.625
  v0_mps: 31.27
  a0_mps2: 0.38
  length_m: 4.63
trajectory: cutin_r01_sv0526_pv0524_f16706.csv
vehicles:
  leader:
    id: 522
    length_m: 5.09
  pv:
    id: 524
    length_m: 4.51
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.38
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.13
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
