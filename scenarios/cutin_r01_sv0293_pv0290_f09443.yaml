schema: mil.scenario/1
name: cutin_r01_sv0293_pv0290_f09443
description: 'Aggressive cut-in (synthetic recording 1): PV 290 changes from lane 2 to lane 1 in front
  of SV 293 at frame 9443 (t = 4.00 s): gap 15.4 m, THW 0.50 s, TTC 6.8 s, v_rel -2.3 m/s; the recorded
  SV braked to -2.6 m/s^2. The SV had no leader before the cut-in. The recorded SV leaves its lane at
  t = 12.40 s. Extended at constant speed beyond the recorded track: PV after t = 10.84 s; recorded SV
  after t = 12.36 s.'
source:
  kind: synthetic
  dataset: mil synth --recordings 1 --duration-s 900 --seed 2027 --lanes 3
  recording_id: 1
  sv_id: 293
  pv_id: 290
  leader_id: 0
  lane_change_frame: 9443
  start_frame: 9343
  lane_change_time_s: 4.0
  frame_rate_hz: 25.0
cutin:
  gap_m: 15.42
  thw_s: 0.4984
  ttc_s: 6.823
  v_sv_mps: 30.94
  v_rel_mps: -2.26
  lateral_speed_mps: 2.32
  min_ax_sv_mps2: -2.6
step_size_s: 0.04
duration_s: 16.0
controller: lstm_mpc
sv:
  x0_m: 69.4
  v0_mps: 31.51
  a0_mps2: 0.11
  length_m: 4.36
trajectory: cutin_r01_sv0293_pv0290_f09443.csv
vehicles:
  leader: null
  pv:
    id: 290
    length_m: 4.0
criteria:
  no_collision: {}
  min_ttc_s:
    threshold: 1.5
  min_gap_m:
    threshold: 2.0
  min_thw_s:
    threshold: 0.24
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
