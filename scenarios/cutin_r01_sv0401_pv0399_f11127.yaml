schema: mil.scenario/1
name: cutin_r01_sv0401_pv0399_f11127
description: 'Aggressive cut-in (synthetic recording 1): PV 399 changes from lane 3 to lane 2 in front
  of SV 401 at frame 11127 (t = 4.00 s): gap 22.6 m, THW 0.82 s, TTC inf s, v_rel +0.3 m/s; the recorded
  SV braked to -2.0 m/s^2. The recorded SV leaves its lane at t = 13.08 s. Extended at constant speed
  beyond the recorded track: leader after t = 5.44 s; PV after t = 11.20 s; recorded SV after t = 13.04
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 401
  pv_id: 399
  leader_id: 393
  lane_change_frame: 11127
  start_frame: 11027
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 22.6
  thw_s: 0.8206
  ttc_s: .inf
  v_sv_mps: 27.54
  v_rel_mps: 0.32
  lateral_speed_mps: 0.89
  min_ax_sv_mps2: -2.0
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 58.705
  v0_mps: 28.38
  a0_mps2: -0.4
  length_m: 3.91
trajectory: cutin_r01_sv0401_pv0399_f11127.csv
vehicles:
  leader:
    id: 393
    length_m: 3.98
  pv:
    id: 399
    length_m: 4.69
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
