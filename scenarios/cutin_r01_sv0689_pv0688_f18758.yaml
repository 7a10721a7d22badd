schema: mil.scenario/1
name: cutin_r01_sv0689_pv0688_f18758
description: 'Aggressive cut-in (synthetic recording 1): PV 688 changes from lane 3 to lane 2 in front
  of SV 689 at frame 18758 (t = 3.72 s): gap 7.6 m, THW 0.28 s, TTC 12.4 s, v_rel -0.6 m/s; the recorded
  SV braked to -2.4 m/s^2. Extended at constant speed beyond the recorded track: leader after t = 8.68
  s; PV after t = 13.48 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 689
  pv_id: 688
  leader_id: 686
  lane_change_frame: 18758
  start_frame: 18665
  lane_change_time_s: 3.72
  frame_rate_hz: 25.0
cutin:
  gap_m: 7.58
  thw_s: 0.2786
  ttc_s: 12.4262
  v_sv_mps: 27.21
  v_rel_mps: -0.61
  lateral_speed_mps: 0.89
  min_ax_sv_mps2: -2.36
step_size_s: 0.04
duration_s: 15.72
controller: lstm_mpc
sv:
  x0_m: 3.14
  v0_mps: 27.01
  a0_mps2: 0.05
  length_m: 4.88
trajectory: cutin_r01_sv0689_pv0688_f18758.csv
vehicles:
  leader:
    id: 686
    length_m: 4.38
  pv:
    id: 688
    length_m: 4.45
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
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
