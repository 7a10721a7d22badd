schema: mil.scenario/1
name: cutin_r01_sv0509_pv0508_f13959
description: 'Aggressive cut-in (synthetic recording 1): PV 508 changes from lane 2 to lane 3 in front
  of SV 509 at frame 13959 (t = 4.00 s): gap 21.5 m, THW 0.66 s, TTC 8.1 s, v_rel -2.7 m/s; the recorded
  SV braked to -2.0 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 12.52 s. Extended at constant speed beyond the recorded track: PV after t = 11.12 s; recorded SV
  after t = 12.48 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 509
  pv_id: 508
  leader_id: 0
  lane_change_frame: 13959
  start_frame: 13859
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 21.47
  thw_s: 0.6622
  ttc_s: 8.1019
  v_sv_mps: 32.42
  v_rel_mps: -2.65
  lateral_speed_mps: 0.89
  min_ax_sv_mps2: -2.03
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 40.22
  v0_mps: 31.53
  a0_mps2: -0.08
  length_m: 4.44
trajectory: cutin_r01_sv0509_pv0508_f13959.csv
vehicles:
  leader: null
  pv:
    id: 508
    length_m: 4.19
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.33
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
