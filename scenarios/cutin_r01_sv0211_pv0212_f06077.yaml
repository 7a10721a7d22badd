schema: mil.scenario/1
name: cutin_r01_sv0211_pv0212_f06077
description: 'Aggressive cut-in (synthetic recording 1): PV 212 changes from lane 3 to lane 2 in front
  of SV 211 at frame 6077 (t = 4.00 s): gap 13.2 m, THW 0.42 s, TTC inf s, v_rel +0.9 m/s; the recorded
  SV braked to -3.7 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 8.96 s. Extended at constant speed beyond the recorded track: PV after t = 7.56 s; recorded SV after
  t = 8.92 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 211
  pv_id: 212
  leader_id: 0
  lane_change_frame: 6077
  start_frame: 5977
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 13.17
  thw_s: 0.4182
  ttc_s: .inf
  v_sv_mps: 31.49
  v_rel_mps: 0.87
  lateral_speed_mps: 0.83
  min_ax_sv_mps2: -3.67
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 158.06
  v0_mps: 30.67
  a0_mps2: 0.36
  length_m: 4.58
trajectory: cutin_r01_sv0211_pv0212_f06077.csv
vehicles:
  leader: null
  pv:
    id: 212
    length_m: 4.41
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.2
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
