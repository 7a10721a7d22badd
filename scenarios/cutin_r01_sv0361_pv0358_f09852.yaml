schema: mil.scenario/1
name: cutin_r01_sv0361_pv0358_f09852
description: 'Aggressive cut-in (synthetic recording 1): PV 358 changes from lane 1 to lane 2 in front
  of SV 361 at frame 9852 (t = 3.52 s): gap 15.5 m, THW 0.63 s, TTC 5.6 s, v_rel -2.8 m/s; the recorded
  SV braked to -2.5 m/s^2. Extended at constant speed beyond the recorded track: leader after t = 15.08
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 361
  pv_id: 358
  leader_id: 356
  lane_change_frame: 9852
  start_frame: 9764
  lane_change_time_s: 3.52
  frame_rate_hz: 25.0
cutin:
  gap_m: 15.5
  thw_s: 0.6319
  ttc_s: 5.5957
  v_sv_mps: 24.53
  v_rel_mps: -2.77
  lateral_speed_mps: 1.0
  min_ax_sv_mps2: -2.47
step_size_s: 0.04
duration_s: 15.52
controller: lstm_mpc
sv:
  x0_m: 3.315
  v0_mps: 24.7
  a0_mps2: -0.47
  length_m: 4.65
trajectory: cutin_r01_sv0361_pv0358_f09852.csv
vehicles:
  leader:
    id: 356
    length_m: 4.23
  pv:
    id: 358
    length_m: 4.71
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.31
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
