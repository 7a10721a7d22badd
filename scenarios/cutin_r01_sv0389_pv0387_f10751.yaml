schema: mil.scenario/1
name: cutin_r01_sv0389_pv0387_f10751
description: 'Aggressive cut-in (synthetic recording 1): PV 387 changes from lane 3 to lane 2 in front
  of SV 389 at frame 10751 (t = 3.44 s): gap 26.8 m, THW 0.84 s, TTC inf s, v_rel +0.9 m/s; the recorded
  SV braked to -2.2 m/s^2. The recorded SV leaves its lane at t = 13.44 s. Extended at constant speed
  beyond the recorded track: leader after t = 5.56 s; PV after t = 11.12 s; recorded SV after t = 13.40
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 389
  pv_id: 387
  leader_id: 385
  lane_change_frame: 10751
  start_frame: 10665
  lane_change_time_s: 3.44
  frame_rate_hz: 25.0
cutin:
  gap_m: 26.82
  thw_s: 0.8363
  ttc_s: .inf
  v_sv_mps: 32.07
  v_rel_mps: 0.92
  lateral_speed_mps: 0.84
  min_ax_sv_mps2: -2.19
step_size_s: 0.04
duration_s: 15.44
controller: lstm_mpc
sv:
  x0_m: 3.51
  v0_mps: 32.63
  a0_mps2: -0.16
  length_m: 4.64
trajectory: cutin_r01_sv0389_pv0387_f10751.csv
vehicles:
  leader:
    id: 385
    length_m: 5.16
  pv:
    id: 387
    length_m: 4.73
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.41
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
