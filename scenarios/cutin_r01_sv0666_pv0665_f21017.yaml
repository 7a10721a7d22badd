schema: mil.scenario/1
name: cutin_r01_sv0666_pv0665_f21017
description: 'Aggressive cut-in (synthetic recording 1): PV 665 changes from lane 3 to lane 2 in front
  of SV 666 at frame 21017 (t = 3.72 s): gap 19.7 m, THW 0.69 s, TTC inf s, v_rel +0.6 m/s; the recorded
  SV braked to -3.3 m/s^2. The recorded SV leaves its lane at t = 14.80 s. Extended at constant speed
  beyond the recorded track: leader after t = 11.68 s; PV after t = 12.84 s; recorded SV after t = 14.76
  s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 666
  pv_id: 665
  leader_id: 663
  lane_change_frame: 21017
  start_frame: 20924
  lane_change_time_s: 3.72
  frame_rate_hz: 25.0
cutin:
  gap_m: 19.71
  thw_s: 0.6918
  ttc_s: .inf
  v_sv_mps: 28.49
  v_rel_mps: 0.55
  lateral_speed_mps: 0.99
  min_ax_sv_mps2: -3.3
step_size_s: 0.04
duration_s: 15.72
controller: lstm_mpc
sv:
  x0_m: 2.655
  v0_mps: 28.19
  a0_mps2: 0.47
  length_m: 4.13
trajectory: cutin_r01_sv0666_pv0665_f21017.csv
vehicles:
  leader:
    id: 663
    length_m: 4.04
  pv:
    id: 665
    length_m: 4.61
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.34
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
