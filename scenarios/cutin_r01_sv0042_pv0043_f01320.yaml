schema: mil.scenario/1
name: cutin_r01_sv0042_pv0043_f01320
description: 'Aggressive cut-in (synthetic recording 1): PV 43 changes from lane 2 to lane 3 in front
  of SV 42 at frame 1320 (t = 4.00 s): gap 23.1 m, THW 0.88 s, TTC inf s, v_rel +1.8 m/s; the recorded
  SV braked to -2.0 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 14.20 s. Extended at constant speed beyond the recorded track: PV after t = 11.48 s; recorded SV
  after t = 14.16 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 42
  pv_id: 43
  leader_id: 0
  lane_change_frame: 1320
  start_frame: 1220
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 23.13
  thw_s: 0.8785
  ttc_s: .inf
  v_sv_mps: 26.33
  v_rel_mps: 1.77
  lateral_speed_mps: 1.45
  min_ax_sv_mps2: -2.03
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 59.155
  v0_mps: 26.34
  a0_mps2: 0.21
  length_m: 5.19
trajectory: cutin_r01_sv0042_pv0043_f01320.csv
vehicles:
  leader: null
  pv:
    id: 43
    length_m: 4.12
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.43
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
