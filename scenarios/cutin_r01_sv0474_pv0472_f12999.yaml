schema: mil.scenario/1
name: cutin_r01_sv0474_pv0472_f12999
description: 'Aggressive cut-in (synthetic recording 1): PV 472 changes from lane 3 to lane 2 in front
  of SV 474 at frame 12999 (t = 3.32 s): gap 19.2 m, THW 0.72 s, TTC 5.7 s, v_rel -3.4 m/s; the recorded
  SV braked to -2.9 m/s^2. Extended at constant speed beyond the recorded track: leader after t = 5.32
  s; PV after t = 14.04 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 474
  pv_id: 472
  leader_id: 467
  lane_change_frame: 12999
  start_frame: 12916
  lane_change_time_s: 3.32
  frame_rate_hz: 25.0
cutin:
  gap_m: 19.22
  thw_s: 0.719
  ttc_s: 5.7202
  v_sv_mps: 26.73
  v_rel_mps: -3.36
  lateral_speed_mps: 1.3
  min_ax_sv_mps2: -2.87
step_size_s: 0.04
duration_s: 15.32
controller: lstm_mpc
sv:
  x0_m: 2.585
  v0_mps: 26.78
  a0_mps2: 0.22
  length_m: 4.25
trajectory: cutin_r01_sv0474_pv0472_f12999.csv
vehicles:
  leader:
    id: 467
    length_m: 5.04
  pv:
    id: 472
    length_m: 4.7
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.35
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
