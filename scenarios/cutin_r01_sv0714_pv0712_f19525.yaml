schema: mil.scenario/1
name: cutin_r01_sv0714_pv0712_f19525
description: 'Aggressive cut-in (synthetic recording 1): PV 712 changes from lane 1 to lane 2 in front
  of SV 714 at frame 19525 (t = 4.00 s): gap 13.0 m, THW 0.44 s, TTC 2.9 s, v_rel -4.5 m/s; the recorded
  SV braked to -3.2 m/s^2. The recorded SV leaves its lane at t = 13.08 s. Extended at constant speed
  beyond the recorded track: leader after t = 9.92 s; PV after t = 11.80 s; recorded SV after t = 13.04
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 714
  pv_id: 712
  leader_id: 711
  lane_change_frame: 19525
  start_frame: 19425
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 12.99
  thw_s: 0.4362
  ttc_s: 2.8931
  v_sv_mps: 29.78
  v_rel_mps: -4.49
  lateral_speed_mps: 0.98
  min_ax_sv_mps2: -3.16
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 58.83
  v0_mps: 30.51
  a0_mps2: -0.19
  length_m: 3.9
trajectory: cutin_r01_sv0714_pv0712_f19525.csv
vehicles:
  leader:
    id: 711
    length_m: 4.39
  pv:
    id: 712
    length_m: 4.84
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.44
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
