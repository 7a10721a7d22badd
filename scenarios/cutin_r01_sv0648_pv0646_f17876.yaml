schema: mil.scenario/1
name: cutin_r01_sv0648_pv0646_f17876
description: 'Aggressive cut-in (synthetic recording 1): PV 646 changes from lane 2 to lane 1 in front
  of SV 648 at frame 17876 (t = 4.00 s): gap 21.7 m, THW 0.89 s, TTC 10.3 s, v_rel -2.1 m/s; the recorded
  SV braked to -1.9 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 9.68 s. Extended at constant speed beyond the recorded track: PV after t = 7.92 s; recorded SV after
  t = 9.64 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 648
  pv_id: 646
  leader_id: 0
  lane_change_frame: 17876
  start_frame: 17776
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 21.73
  thw_s: 0.8891
  ttc_s: 10.25
  v_sv_mps: 24.44
  v_rel_mps: -2.12
  lateral_speed_mps: 1.26
  min_ax_sv_mps2: -1.92
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 193.43
  v0_mps: 25.75
  a0_mps2: -0.11
  length_m: 4.66
trajectory: cutin_r01_sv0648_pv0646_f17876.csv
vehicles:
  leader: null
  pv:
    id: 646
    length_m: 3.93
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
