schema: mil.scenario/1
name: cutin_r01_sv0413_pv0410_f13156
description: 'Aggressive cut-in (synthetic recording 1): PV 410 changes from lane 1 to lane 2 in front
  of SV 413 at frame 13156 (t = 4.00 s): gap 21.0 m, THW 0.74 s, TTC 7.0 s, v_rel -3.0 m/s; the recorded
  SV braked to -1.6 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 9.20 s. Extended at constant speed beyond the recorded track: PV after t = 8.00 s; recorded SV after
  t = 9.16 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 413
  pv_id: 410
  leader_id: 0
  lane_change_frame: 13156
  start_frame: 13056
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 21.02
  thw_s: 0.7412
  ttc_s: 6.9603
  v_sv_mps: 28.36
  v_rel_mps: -3.02
  lateral_speed_mps: 0.95
  min_ax_sv_mps2: -1.62
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 173.085
  v0_mps: 28.22
  a0_mps2: 0.11
  length_m: 4.59
trajectory: cutin_r01_sv0413_pv0410_f13156.csv
vehicles:
  leader: null
  pv:
    id: 410
    length_m: 4.83
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.37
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
