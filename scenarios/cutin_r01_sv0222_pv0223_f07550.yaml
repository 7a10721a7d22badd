schema: mil.scenario/1
name: cutin_r01_sv0222_pv0223_f07550
description: 'Aggressive cut-in (synthetic recording 1): PV 223 changes from lane 3 to lane 2 in front
  of SV 222 at frame 7550 (t = 4.00 s): gap 17.2 m, THW 0.65 s, TTC inf s, v_rel +2.1 m/s; the recorded
  SV braked to -2.6 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 8.44 s. Extended at constant speed beyond the recorded track: PV after t = 6.92 s; recorded SV after
  t = 8.40 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 222
  pv_id: 223
  leader_id: 0
  lane_change_frame: 7550
  start_frame: 7450
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 17.16
  thw_s: 0.6463
  ttc_s: .inf
  v_sv_mps: 26.55
  v_rel_mps: 2.08
  lateral_speed_mps: 1.21
  min_ax_sv_mps2: -2.58
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 205.685
  v0_mps: 26.49
  a0_mps2: 0.08
  length_m: 4.31
trajectory: cutin_r01_sv0222_pv0223_f07550.csv
vehicles:
  leader: null
  pv:
    id: 223
    length_m: 4.21
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.32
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
