schema: mil.scenario/1
name: cutin_r01_sv0604_pv0600_f19139
description: 'Aggressive cut-in (synthetic recording 1): PV 600 changes from lane 1 to lane 2 in front
  of SV 604 at frame 19139 (t = 4.00 s): gap 26.7 m, THW 0.86 s, TTC 7.2 s, v_rel -3.7 m/s; the recorded
  SV braked to -1.5 m/s^2. The recorded SV leaves its lane at t = 11.28 s. Extended at constant speed
  beyond the recorded track: leader after t = 7.68 s; PV after t = 9.92 s; recorded SV after t = 11.24
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 604
  pv_id: 600
  leader_id: 601
  lane_change_frame: 19139
  start_frame: 19039
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 26.72
  thw_s: 0.8594
  ttc_s: 7.2412
  v_sv_mps: 31.09
  v_rel_mps: -3.69
  lateral_speed_mps: 1.63
  min_ax_sv_mps2: -1.49
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 91.905
  v0_mps: 30.31
  a0_mps2: 0.01
  length_m: 4.71
trajectory: cutin_r01_sv0604_pv0600_f19139.csv
vehicles:
  leader:
    id: 601
    length_m: 4.91
  pv:
    id: 600
    length_m: 4.85
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.42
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
