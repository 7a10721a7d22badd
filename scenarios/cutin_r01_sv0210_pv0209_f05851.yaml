schema: mil.scenario/1
name: cutin_r01_sv0210_pv0209_f05851
description: 'Aggressive cut-in (synthetic recording 1): PV 209 changes from lane 2 to lane 3 in front
  of SV 210 at frame 5851 (t = 3.16 s): gap 14.0 m, THW 0.50 s, TTC inf s, v_rel +0.3 m/s; the recorded
  SV braked to -3.0 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 11.28 s. Extended at constant speed beyond the recorded track: PV after t = 13.04 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 210
  pv_id: 209
  leader_id: 0
  lane_change_frame: 5851
  start_frame: 5772
  lane_change_time_s: 3.16
  frame_rate_hz: 25.0
cutin:
  gap_m: 13.99
  thw_s: 0.5036
  ttc_s: .inf
  v_sv_mps: 27.78
  v_rel_mps: 0.32
  lateral_speed_mps: 1.15
  min_ax_sv_mps2: -2.95
step_size_s: 0.04
duration_s: 15.16
controller: lstm_mpc
sv:
  x0_m: 2.885
  v0_mps: 27.98
  a0_mps2: -0.03
  length_m: 4.99
trajectory: cutin_r01_sv0210_pv0209_f05851.csv
vehicles:
  leader: null
  pv:
    id: 209
    length_m: 3.9
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.25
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
