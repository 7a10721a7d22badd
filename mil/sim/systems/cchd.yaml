schema: mil.system/1
name: cchd
description: >-
  The UN R157 careful and competent human driver (Annex 4 Appendix 3) as a system: the driver FMU (model 1) commands the plant with a negligible actuator lag (tau_s 0.001 s; the model's 0.6 s ramp is the brake build-up). Keeps its speed until it perceives the cut-in risk (0.375 m lateral movement + 0.4 s), brakes 0.75 s later ramping to 0.774 g while faster than the PV. The reference of the un_r157_avoidable criterion.
fmus:
  plant:
    fmu: plant
    parameters:
      x0_m: scenario.sv.x0_m
      v0_mps: scenario.sv.v0_mps
      a0_mps2: scenario.sv.a0_mps2
      length_m: scenario.sv.length_m
      tau_s: 0.001
  driver:
    fmu: driver
    parameters:
      model: 1
connections:
  - {from: plant.gap_m, to: driver.gap_m}
  - {from: plant.v_rel_mps, to: driver.v_rel_mps}
  - {from: plant.v_mps, to: driver.v_mps}
  - {from: plant.has_target, to: driver.has_target}
  - {from: driver.a_cmd_mps2, to: plant.a_cmd_mps2}
inputs:
  - {from: scenario.leader_x_m, to: plant.leader_x_m}
  - {from: scenario.leader_v_mps, to: plant.leader_v_mps}
  - {from: scenario.leader_in_lane, to: plant.leader_in_lane}
  # no leader (null): its in_lane is 0 throughout, the length is a placeholder
  - {from: scenario.vehicles.leader.length_m, to: plant.leader_length_m, default: 4.5}
  - {from: scenario.pv_x_m, to: plant.pv_x_m}
  - {from: scenario.pv_v_mps, to: [plant.pv_v_mps, driver.pv_v_mps]}
  - {from: scenario.pv_acquired, to: plant.pv_in_lane}   # target acquisition: docs/running.md
  - {from: scenario.vehicles.pv.length_m, to: plant.pv_length_m}
  - {from: scenario.pv_intrusion_m, to: driver.pv_intrusion_m}
