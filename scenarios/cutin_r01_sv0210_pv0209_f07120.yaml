schema: mil.scenario/1
name: cutin_r01_sv0210_pv0209_f07120
description: 'Aggressive cut-in (synthetic recording 1): PV 209 changes from lane 2 to lane 3 in front
  of SV 210 at frame 7120 (t = 4.00 s): gap 17.9 m, THW 0.56 s, TTC 40.8 s, v_rel -0.4 m/s; the recorded
  SV braked to -1.3 m/s^2. The recorded SV leaves its lane at t = 9.92 s. Extended at constant speed beyond
  the recorded track: leader after t = 6.56 s; PV after t = 8.88 s; recorded SV after t = 9.88 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 210
  pv_id: 209
  leader_id: 208
  lane_change_frame: 7120
  start_frame: 7020
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 17.95
  thw_s: 0.5643
  ttc_s: 40.7955
  v_sv_mps: 31.81
  v_rel_mps: -0.44
  lateral_speed_mps: 1.06
  min_ax_sv_mps2: -1.3
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 109.14
  v0_mps: 31.42
  a0_mps2: 0.26
  length_m: 4.44
trajectory: cutin_r01_sv0210_pv0209_f07120.csv
vehicles:
  leader:
    id: 208
    length_m: 4.46
  pv:
    id: 209
    length_m: 4.46
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.28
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
