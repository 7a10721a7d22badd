schema: mil.scenario/1
name: cutin_r01_sv0643_pv0641_f17550
description: 'Aggressive cut-in (synthetic recording 1): PV 641 changes from lane 1 to lane 2 in front
  of SV 643 at frame 17550 (t = 3.52 s): gap 15.6 m, THW 0.64 s, TTC inf s, v_rel +0.1 m/s; the recorded
  SV braked to -2.4 m/s^2. Extended at constant speed beyond the recorded track: leader after t = 14.68
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 643
  pv_id: 641
  leader_id: 639
  lane_change_frame: 17550
  start_frame: 17462
  lane_change_time_s: 3.52
  frame_rate_hz: 25.0
cutin:
  gap_m: 15.63
  thw_s: 0.6385
  ttc_s: .inf
  v_sv_mps: 24.48
  v_rel_mps: 0.12
  lateral_speed_mps: 1.35
  min_ax_sv_mps2: -2.37
step_size_s: 0.04
duration_s: 15.52
controller: lstm_mpc
sv:
  x0_m: 3.07
  v0_mps: 24.83
  a0_mps2: 0.3
  length_m: 4.4
trajectory: cutin_r01_sv0643_pv0641_f17550.csv
vehicles:
  leader:
    id: 639
    length_m: 12.53
  pv:
    id: 641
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
