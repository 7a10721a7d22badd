schema: mil.scenario/1
name: cutin_r01_sv0570_pv0568_f15588
description: 'Aggressive cut-in (synthetic recording 1): PV 568 changes from lane 3 to lane 2 in front
  of SV 570 at frame 15588 (t = 4.00 s): gap 15.3 m, THW 0.47 s, TTC 4.7 s, v_rel -3.3 m/s; the recorded
  SV braked to -2.5 m/s^2. The recorded SV leaves its lane at t = 9.68 s. Extended at constant speed beyond
  the recorded track: leader after t = 7.08 s; PV after t = 8.72 s; recorded SV after t = 9.64 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 570
  pv_id: 568
  leader_id: 569
  lane_change_frame: 15588
  start_frame: 15488
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 15.27
  thw_s: 0.4691
  ttc_s: 4.6555
  v_sv_mps: 32.55
  v_rel_mps: -3.28
  lateral_speed_mps: 2.56
  min_ax_sv_mps2: -2.49
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 119.73
  v0_mps: 33.07
  a0_mps2: -0.04
  length_m: 5.12
trajectory: cutin_r01_sv0570_pv0568_f15588.csv
vehicles:
  leader:
    id: 569
    length_m: 5.19
  pv:
    id: 568
    length_m: 5.04
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.23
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
