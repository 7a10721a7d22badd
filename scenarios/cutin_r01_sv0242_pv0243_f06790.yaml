schema: mil.scenario/1
name: cutin_r01_sv0242_pv0243_f06790
description: 'Aggressive cut-in (synthetic recording 1): PV 243 changes from lane 2 to lane 3 in front
  of SV 242 at frame 6790 (t = 4.00 s): gap 8.2 m, THW 0.27 s, TTC inf s, v_rel +1.8 m/s; the recorded
  SV braked to -2.8 m/s^2. The recorded SV leaves its lane at t = 12.36 s. Extended at constant speed
  beyond the recorded track: leader after t = 9.88 s; PV after t = 11.12 s; recorded SV after t = 12.32
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 242
  pv_id: 243
  leader_id: 240
  lane_change_frame: 6790
  start_frame: 6690
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 8.2
  thw_s: 0.2716
  ttc_s: .inf
  v_sv_mps: 30.19
  v_rel_mps: 1.75
  lateral_speed_mps: 1.94
  min_ax_sv_mps2: -2.84
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 56.785
  v0_mps: 29.62
  a0_mps2: 0.02
  length_m: 4.61
trajectory: cutin_r01_sv0242_pv0243_f06790.csv
vehicles:
  leader:
    id: 240
    length_m: 4.42
  pv:
    id: 243
    length_m: 5.2
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.13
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
