schema: mil.scenario/1
name: cutin_r01_sv0495_pv0493_f15742
description: 'Aggressive cut-in (synthetic recording 1): PV 493 changes from lane 2 to lane 3 in front
  of SV 495 at frame 15742 (t = 4.00 s): gap 16.2 m, THW 0.45 s, TTC 3.7 s, v_rel -4.3 m/s; the recorded
  SV braked to -2.1 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 9.40 s. Extended at constant speed beyond the recorded track: PV after t = 8.60 s; recorded SV after
  t = 9.36 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 495
  pv_id: 493
  leader_id: 0
  lane_change_frame: 15742
  start_frame: 15642
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 16.24
  thw_s: 0.4484
  ttc_s: 3.7333
  v_sv_mps: 36.22
  v_rel_mps: -4.35
  lateral_speed_mps: 1.23
  min_ax_sv_mps2: -2.12
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 100.875
  v0_mps: 35.97
  a0_mps2: 0.09
  length_m: 4.25
trajectory: cutin_r01_sv0495_pv0493_f15742.csv
vehicles:
  leader: null
  pv:
    id: 493
    length_m: 4.93
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.22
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
