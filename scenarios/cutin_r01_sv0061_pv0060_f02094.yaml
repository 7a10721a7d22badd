schema: mil.scenario/1
name: cutin_r01_sv0061_pv0060_f02094
description: 'Aggressive cut-in (synthetic recording 1): PV 60 changes from lane 1 to lane 2 in front
  of SV 61 at frame 2094 (t = 4.00 s): gap 27.1 m, THW 0.78 s, TTC 6.2 s, v_rel -4.3 m/s; the recorded
  SV braked to -2.1 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 9.16 s. Extended at constant speed beyond the recorded track: PV after t = 8.12 s; recorded SV after
  t = 9.12 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 61
  pv_id: 60
  leader_id: 0
  lane_change_frame: 2094
  start_frame: 1994
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 27.06
  thw_s: 0.7785
  ttc_s: 6.235
  v_sv_mps: 34.76
  v_rel_mps: -4.34
  lateral_speed_mps: 2.12
  min_ax_sv_mps2: -2.12
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 115.2
  v0_mps: 35.2
  a0_mps2: 0.04
  length_m: 4.78
trajectory: cutin_r01_sv0061_pv0060_f02094.csv
vehicles:
  leader: null
  pv:
    id: 60
    length_m: 3.96
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.38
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
