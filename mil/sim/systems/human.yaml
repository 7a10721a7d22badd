schema: mil.system/1
name: human
description: >-
  The recorded human driver as reference: the SV's recorded acceleration sv_a_mps2 is
  commanded to the plant with a negligible actuator lag (tau_s 0.001 s; the recording
  already is the vehicle's response), so the plant reproduces the human's motion (up to
  integration drift) and its sensor measures gap, TTC and THW to the replayed vehicles.
fmus:
  plant:
    fmu: plant
    parameters:
      x0_m: scenario.sv.x0_m
      v0_mps: scenario.sv.v0_mps
      a0_mps2: scenario.sv.a0_mps2
      length_m: scenario.sv.length_m
      tau_s: 0.001
inputs:
  - {from: scenario.sv_a_mps2, to: plant.a_cmd_mps2}
  - {from: scenario.pv_x_m, to: plant.pv_x_m}
  - {from: scenario.pv_v_mps, to: plant.pv_v_mps}
  - {from: scenario.pv_acquired, to: plant.pv_in_lane}   # target acquisition: docs/running.md
  - {from: scenario.vehicles.pv.length_m, to: plant.pv_length_m}
  - {from: scenario.leader_x_m, to: plant.leader_x_m}
  - {from: scenario.leader_v_mps, to: plant.leader_v_mps}
  - {from: scenario.leader_in_lane, to: plant.leader_in_lane}
  - {from: scenario.vehicles.leader.length_m, to: plant.leader_length_m, default: 4.5}
