schema: mil.scenario/1
name: cutin_r01_sv0744_pv0741_f20464
description: 'Aggressive cut-in (synthetic recording 1): PV 741 changes from lane 2 to lane 3 in front
  of SV 744 at frame 20464 (t = 4.00 s): gap 24.7 m, THW 0.79 s, TTC 21.3 s, v_rel -1.2 m/s; the recorded
  SV braked to -2.8 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 10.52 s. Extended at constant speed beyond the recorded track: PV after t = 9.08 s; recorded SV
  after t = 10.48 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 744
  pv_id: 741
  leader_id: 0
  lane_change_frame: 20464
  start_frame: 20364
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 24.73
  thw_s: 0.7878
  ttc_s: 21.319
  v_sv_mps: 31.39
  v_rel_mps: -1.16
  lateral_speed_mps: 0.96
  min_ax_sv_mps2: -2.78
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 104.365
  v0_mps: 31.1
  a0_mps2: 0.31
  length_m: 4.71
trajectory: cutin_r01_sv0744_pv0741_f20464.csv
vehicles:
  leader: null
  pv:
    id: 741
    length_m: 4.48
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.39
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
