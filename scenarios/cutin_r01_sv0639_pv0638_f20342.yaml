schema: mil.scenario/1
name: cutin_r01_sv0639_pv0638_f20342
description: 'Aggressive cut-in (synthetic recording 1): PV 638 changes from lane 3 to lane 2 in front
  of SV 639 at frame 20342 (t = 2.56 s): gap 23.2 m, THW 0.79 s, TTC 13.8 s, v_rel -1.7 m/s; the recorded
  SV braked to -2.5 m/s^2. The SV had no leader before the cut-in. Extended at constant speed beyond the
  recorded track: PV after t = 12.24 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 639
  pv_id: 638
  leader_id: 0
  lane_change_frame: 20342
  start_frame: 20278
  lane_change_time_s: 2.56
  frame_rate_hz: 25.0
cutin:
  gap_m: 23.24
  thw_s: 0.7894
  ttc_s: 13.7515
  v_sv_mps: 29.44
  v_rel_mps: -1.69
  lateral_speed_mps: 1.18
  min_ax_sv_mps2: -2.46
step_size_s: 0.04
duration_s: 14.56
controller: lstm_mpc
sv:
  x0_m: 2.98
  v0_mps: 29.68
  a0_mps2: -0.14
  length_m: 4.62
trajectory: cutin_r01_sv0639_pv0638_f20342.csv
vehicles:
  leader: null
  pv:
    id: 638
    length_m: 4.53
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.39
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
