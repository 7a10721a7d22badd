schema: mil.scenario/1
name: cutin_r01_sv0335_pv0334_f09068
description: 'Aggressive cut-in (synthetic recording 1): PV 334 changes from lane 2 to lane 3 in front
  of SV 335 at frame 9068 (t = 4.00 s): gap 8.4 m, THW 0.26 s, TTC 3.2 s, v_rel -2.6 m/s; the recorded
  SV braked to -3.8 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 12.96 s. Extended at constant speed beyond the recorded track: PV after t = 11.52 s; recorded SV
  after t = 12.96 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 335
  pv_id: 334
  leader_id: 0
  lane_change_frame: 9068
  start_frame: 8968
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 8.35
  thw_s: 0.2567
  ttc_s: 3.2115
  v_sv_mps: 32.53
  v_rel_mps: -2.6
  lateral_speed_mps: 2.38
  min_ax_sv_mps2: -3.79
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 22.83
  v0_mps: 32.59
  a0_mps2: -0.12
  length_m: 4.08
trajectory: cutin_r01_sv0335_pv0334_f09068.csv
vehicles:
  leader: null
  pv:
    id: 334
    length_m: 4.44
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
