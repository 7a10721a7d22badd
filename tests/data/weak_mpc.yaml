schema: mil.system/1
name: weak_mpc
description: >-
  Test system, deliberately unsafe.
  MPC alone: the ACC controller follows the nearest in-lane vehicle with its constant
  time-gap policy, without a reference (use_ref false).
fmus:
  plant:
    fmu: plant
    parameters:
      x0_m: scenario.sv.x0_m
      v0_mps: scenario.sv.v0_mps
      a0_mps2: scenario.sv.a0_mps2
      length_m: scenario.sv.length_m
  controller:
    fmu: controller
    parameters:
      # the driver's set speed: the SV's recorded speed at the scenario start (mil extract
      # writes sv.v_set_mps); MathWorks' 30 m/s where a scenario has none
      v_set_mps: {value: scenario.sv.v_set_mps, default: 30.0}
      use_ref: false
      a_min_mps2: -1.0  # deliberately weak: brakes at most 1 m/s^2
connections:
  - {from: plant.gap_m, to: controller.gap_m}
  - {from: plant.v_rel_mps, to: controller.v_rel_mps}
  - {from: plant.v_mps, to: controller.v_mps}
  - {from: plant.a_mps2, to: controller.a_mps2}
  - {from: plant.has_target, to: controller.has_target}
  - {from: controller.a_cmd_mps2, to: plant.a_cmd_mps2}
inputs:
  - {from: scenario.leader_x_m, to: plant.leader_x_m}
  - {from: scenario.leader_v_mps, to: plant.leader_v_mps}
  - {from: scenario.leader_in_lane, to: plant.leader_in_lane}
  # no leader (null): its in_lane is 0 throughout, the length is a placeholder
  - {from: scenario.vehicles.leader.length_m, to: plant.leader_length_m, default: 4.5}
  - {from: scenario.pv_x_m, to: plant.pv_x_m}
  - {from: scenario.pv_v_mps, to: plant.pv_v_mps}
  - {from: scenario.pv_acquired, to: plant.pv_in_lane}   # target acquisition: docs/running.md
  - {from: scenario.vehicles.pv.length_m, to: plant.pv_length_m}
  - {value: 0.0, to: "controller.a_ref_{k}", k: [1, 30]}   # unused without use_ref
