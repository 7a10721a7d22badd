schema: mil.scenario/1
name: cutin_r01_sv0584_pv0582_f18599
description: 'Aggressive cut-in (synthetic recording 1): PV 582 changes from lane 2 to lane 3 in front
  of SV 584 at frame 18599 (t = 3.56 s): gap 8.3 m, THW 0.26 s, TTC 6.6 s, v_rel -1.3 m/s; the recorded
  SV braked to -2.2 m/s^2. The recorded SV leaves its lane at t = 10.72 s. Extended at constant speed
  beyond the recorded track: leader after t = 10.84 s; PV after t = 12.04 s; recorded SV after t = 13.08
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 584
  pv_id: 582
  leader_id: 580
  lane_change_frame: 18599
  start_frame: 18510
  lane_change_time_s: 3.56
  frame_rate_hz: 25.0
cutin:
  gap_m: 8.34
  thw_s: 0.259
  ttc_s: 6.5669
  v_sv_mps: 32.2
  v_rel_mps: -1.27
  lateral_speed_mps: 1.1
  min_ax_sv_mps2: -2.24
step_size_s: 0.04
duration_s: 15.56
controller: lstm_mpc
sv:
  x0_m: 3.3
  v0_mps: 31.67
  a0_mps2: -0.14
  length_m: 5.08
trajectory: cutin_r01_sv0584_pv0582_f18599.csv
vehicles:
  leader:
    id: 580
    length_m: 4.0
  pv:
    id: 582
    length_m: 4.46
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.12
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
