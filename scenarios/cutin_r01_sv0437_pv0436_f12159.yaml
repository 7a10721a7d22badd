schema: mil.scenario/1
name: cutin_r01_sv0437_pv0436_f12159
description: 'Aggressive cut-in (synthetic recording 1): PV 436 changes from lane 2 to lane 3 in front
  of SV 437 at frame 12159 (t = 4.00 s): gap 6.3 m, THW 0.18 s, TTC 2.1 s, v_rel -3.0 m/s; the recorded
  SV braked to -4.1 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 9.72 s. Extended at constant speed beyond the recorded track: PV after t = 8.84 s; recorded SV after
  t = 9.68 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 437
  pv_id: 436
  leader_id: 0
  lane_change_frame: 12159
  start_frame: 12059
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 6.32
  thw_s: 0.181
  ttc_s: 2.0789
  v_sv_mps: 34.91
  v_rel_mps: -3.04
  lateral_speed_mps: 0.96
  min_ax_sv_mps2: -4.06
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 107.375
  v0_mps: 34.39
  a0_mps2: 0.29
  length_m: 4.73
trajectory: cutin_r01_sv0437_pv0436_f12159.csv
vehicles:
  leader: null
  pv:
    id: 436
    length_m: 4.08
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.03
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.09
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
