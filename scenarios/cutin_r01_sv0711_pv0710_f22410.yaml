schema: mil.scenario/1
name: cutin_r01_sv0711_pv0710_f22410
description: 'Aggressive cut-in (synthetic recording 1): PV 710 changes from lane 2 to lane 3 in front
  of SV 711 at frame 22410 (t = 2.92 s): gap 12.2 m, THW 0.41 s, TTC 122.5 s, v_rel -0.1 m/s; the recorded
  SV braked to -2.9 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 6.56 s. Extended at constant speed beyond the recorded track: PV after t = 6.52 s; recorded SV after
  t = 6.52 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 711
  pv_id: 710
  leader_id: 0
  lane_change_frame: 22410
  start_frame: 22337
  lane_change_time_s: 2.92
  frame_rate_hz: 25.0
cutin:
  gap_m: 12.25
  thw_s: 0.4098
  ttc_s: 122.5
  v_sv_mps: 29.89
  v_rel_mps: -0.1
  lateral_speed_mps: 1.48
  min_ax_sv_mps2: -2.9
step_size_s: 0.04
duration_s: 14.92
controller: lstm_mpc
sv:
  x0_m: 3.255
  v0_mps: 29.6
  a0_mps2: -0.01
  length_m: 4.67
trajectory: cutin_r01_sv0711_pv0710_f22410.csv
vehicles:
  leader: null
  pv:
    id: 710
    length_m: 4.44
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.2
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
