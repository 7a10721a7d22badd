schema: mil.scenario/1
name: cutin_r01_sv0101_pv0098_f02947
description: 'Aggressive cut-in (synthetic recording 1): PV 98 changes from lane 2 to lane 3 in front
  of SV 101 at frame 2947 (t = 4.00 s): gap 28.0 m, THW 0.89 s, TTC 9.7 s, v_rel -2.9 m/s; the recorded
  SV braked to -1.4 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 13.56 s. Extended at constant speed beyond the recorded track: PV after t = 11.60 s; recorded SV
  after t = 13.52 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 101
  pv_id: 98
  leader_id: 0
  lane_change_frame: 2947
  start_frame: 2847
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 28.04
  thw_s: 0.889
  ttc_s: 9.7024
  v_sv_mps: 31.54
  v_rel_mps: -2.89
  lateral_speed_mps: 1.25
  min_ax_sv_mps2: -1.44
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 3.91
  v0_mps: 31.89
  a0_mps2: -0.01
  length_m: 4.96
trajectory: cutin_r01_sv0101_pv0098_f02947.csv
vehicles:
  leader: null
  pv:
    id: 98
    length_m: 5.04
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.44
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
