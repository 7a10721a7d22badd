schema: mil.scenario/1
name: cutin_r01_sv0170_pv0168_f05901
description: 'Aggressive cut-in (synthetic recording 1): PV 168 changes from lane 3 to lane 2 in front
  of SV 170 at frame 5901 (t = 4.00 s): gap 22.3 m, THW 0.81 s, TTC 9.4 s, v_rel -2.4 m/s; the recorded
  SV braked to -1.3 m/s^2. The recorded SV leaves its lane at t = 10.96 s. Extended at constant speed
  beyond the recorded track: leader after t = 6.88 s; PV after t = 9.72 s; recorded SV after t = 10.92
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 170
  pv_id: 168
  leader_id: 164
  lane_change_frame: 5901
  start_frame: 5801
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 22.34
  thw_s: 0.8094
  ttc_s: 9.4262
  v_sv_mps: 27.6
  v_rel_mps: -2.37
  lateral_speed_mps: 1.76
  min_ax_sv_mps2: -1.3
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 127.695
  v0_mps: 28.79
  a0_mps2: -0.15
  length_m: 4.61
trajectory: cutin_r01_sv0170_pv0168_f05901.csv
vehicles:
  leader:
    id: 164
    length_m: 12.3
  pv:
    id: 168
    length_m: 4.29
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
