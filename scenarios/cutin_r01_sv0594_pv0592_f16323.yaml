schema: mil.scenario/1
name: cutin_r01_sv0594_pv0592_f16323
description: 'Aggressive cut-in (synthetic recording 1): PV 592 changes from lane 1 to lane 2 in front
  of SV 594 at frame 16323 (t = 3.56 s): gap 15.4 m, THW 0.50 s, TTC 13.3 s, v_rel -1.2 m/s; the recorded
  SV braked to -2.1 m/s^2. The recorded SV leaves its lane at t = 14.40 s. Extended at constant speed
  beyond the recorded track: leader after t = 7.40 s; PV after t = 12.88 s; recorded SV after t = 14.36
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 594
  pv_id: 592
  leader_id: 588
  lane_change_frame: 16323
  start_frame: 16234
  lane_change_time_s: 3.56
  frame_rate_hz: 25.0
cutin:
  gap_m: 15.39
  thw_s: 0.5041
  ttc_s: 13.2672
  v_sv_mps: 30.53
  v_rel_mps: -1.16
  lateral_speed_mps: 0.94
  min_ax_sv_mps2: -2.06
step_size_s: 0.04
duration_s: 15.56
controller: lstm_mpc
sv:
  x0_m: 3.195
  v0_mps: 30.76
  a0_mps2: 0.05
  length_m: 4.29
trajectory: cutin_r01_sv0594_pv0592_f16323.csv
vehicles:
  leader:
    id: 588
    length_m: 13.26
  pv:
    id: 592
    length_m: 5.07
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
