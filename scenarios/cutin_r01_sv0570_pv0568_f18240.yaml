schema: mil.scenario/1
name: cutin_r01_sv0570_pv0568_f18240
description: 'Aggressive cut-in (synthetic recording 1): PV 568 changes from lane 2 to lane 3 in front
  of SV 570 at frame 18240 (t = 3.16 s): gap 15.0 m, THW 0.48 s, TTC inf s, v_rel +0.4 m/s; the recorded
  SV braked to -1.9 m/s^2. The recorded SV leaves its lane at t = 13.84 s. Extended at constant speed
  beyond the recorded track: leader after t = 10.52 s; PV after t = 11.96 s; recorded SV after t = 13.80
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 570
  pv_id: 568
  leader_id: 567
  lane_change_frame: 18240
  start_frame: 18161
  lane_change_time_s: 3.16
  frame_rate_hz: 25.0
cutin:
  gap_m: 15.03
  thw_s: 0.4793
  ttc_s: .inf
  v_sv_mps: 31.36
  v_rel_mps: 0.4
  lateral_speed_mps: 0.85
  min_ax_sv_mps2: -1.95
step_size_s: 0.04
duration_s: 15.16
controller: lstm_mpc
sv:
  x0_m: 3.225
  v0_mps: 30.45
  a0_mps2: 0.27
  length_m: 4.81
trajectory: cutin_r01_sv0570_pv0568_f18240.csv
vehicles:
  leader:
    id: 567
    length_m: 4.47
  pv:
    id: 568
    length_m: 4.57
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
