schema: mil.scenario/1
name: cutin_r01_sv0631_pv0630_f17297
description: 'Aggressive cut-in (synthetic recording 1): PV 630 changes from lane 2 to lane 3 in front
  of SV 631 at frame 17297 (t = 3.36 s): gap 14.9 m, THW 0.42 s, TTC 5.5 s, v_rel -2.7 m/s; the recorded
  SV braked to -3.9 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 11.16 s. Extended at constant speed beyond the recorded track: PV after t = 11.36 s; recorded SV
  after t = 12.84 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 631
  pv_id: 630
  leader_id: 0
  lane_change_frame: 17297
  start_frame: 17213
  lane_change_time_s: 3.36
  frame_rate_hz: 25.0
cutin:
  gap_m: 14.89
  thw_s: 0.4224
  ttc_s: 5.5353
  v_sv_mps: 35.25
  v_rel_mps: -2.69
  lateral_speed_mps: 1.29
  min_ax_sv_mps2: -3.9
step_size_s: 0.04
duration_s: 15.36
controller: lstm_mpc
sv:
  x0_m: 2.675
  v0_mps: 35.23
  a0_mps2: -0.02
  length_m: 4.71
trajectory: cutin_r01_sv0631_pv0630_f17297.csv
vehicles:
  leader: null
  pv:
    id: 630
    length_m: 4.29
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.21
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
