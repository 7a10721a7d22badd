schema: mil.scenario/1
name: cutin_r01_sv0339_pv0338_f10894
description: 'Aggressive cut-in (synthetic recording 1): PV 338 changes from lane 3 to lane 2 in front
  of SV 339 at frame 10894 (t = 4.00 s): gap 25.9 m, THW 0.82 s, TTC inf s, v_rel +1.8 m/s; the recorded
  SV braked to -1.7 m/s^2. The recorded SV leaves its lane at t = 12.40 s. Extended at constant speed
  beyond the recorded track: leader after t = 7.72 s; PV after t = 10.72 s; recorded SV after t = 12.36
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 339
  pv_id: 338
  leader_id: 334
  lane_change_frame: 10894
  start_frame: 10794
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 25.87
  thw_s: 0.8169
  ttc_s: .inf
  v_sv_mps: 31.67
  v_rel_mps: 1.75
  lateral_speed_mps: 2.47
  min_ax_sv_mps2: -1.66
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 34.655
  v0_mps: 32.0
  a0_mps2: -0.27
  length_m: 4.49
trajectory: cutin_r01_sv0339_pv0338_f10894.csv
vehicles:
  leader:
    id: 334
    length_m: 3.94
  pv:
    id: 338
    length_m: 4.36
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.4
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
