"""The plant FMU's interface on the vehicle core: inputs -> step -> outputs (no FMI here).

One place for what turns the FMU's inputs (the command and the two replayed vehicles) into
calls of :class:`plant_core.Plant` and its state and sensor reading into outputs. The FMU
wrapper (``plant_fmu.py``) and mil's in-process reference loop (``mil/sim/reference.py``)
both call it.
"""
from __future__ import annotations

from collections.abc import Mapping

if __package__:  # in the source tree (fmus.plant.plant_adapter): from the package
    from . import plant_core
else:  # a flat module inside the FMU, staged beside plant_core.py by fmus/build.py
    import plant_core

#: The replayed vehicles, as the prefixes of their inputs.
VEHICLES = ("leader", "pv")
#: Start values of the initial state and of the inputs: no vehicle within 10 km.
INITIAL_STATE = {"x0_m": 0.0, "v0_mps": 25.0, "a0_mps2": 0.0}
INPUT_START: dict[str, float | bool] = {"a_cmd_mps2": 0.0}
for _who in VEHICLES:
    INPUT_START.update({f"{_who}_x_m": 1.0e4, f"{_who}_v_mps": 0.0, f"{_who}_length_m": 4.5,
                        f"{_who}_in_lane": False})
#: Outputs that read the replayed vehicles (direct feedthrough), the others the state.
SENSOR_OUTPUTS = ("gap_m", "v_rel_mps", "ttc_s", "thw_s", "has_target", "collision", "pv_d_m")
STATE_OUTPUTS = ("x_m", "v_mps", "a_mps2")


def make_plant(values: Mapping[str, object]) -> plant_core.Plant:
    """A plant from parameter values by name (PlantParams fields and the initial state
    x0_m, v0_mps, a0_mps2; other names are ignored), as floats like the FMU's Reals."""
    fields = plant_core.PlantParams.__dataclass_fields__
    params = plant_core.PlantParams(**{k: float(v) for k, v in values.items() if k in fields})
    x0, v0, a0 = (float(values.get(k, start)) for k, start in INITIAL_STATE.items())
    return plant_core.Plant(params, x0, v0, a0)


def vehicles(inputs: Mapping[str, object]) -> tuple[plant_core.Vehicle, ...]:
    """The replayed leader and PV from the inputs by name."""
    return tuple(plant_core.Vehicle(inputs[f"{w}_x_m"], inputs[f"{w}_v_mps"],
                                    inputs[f"{w}_length_m"], bool(inputs[f"{w}_in_lane"]))
                 for w in VEHICLES)


class PlantAdapter:
    """One plant step, and its outputs, on a :class:`~plant_core.Plant`."""

    def __init__(self, core: plant_core.Plant):
        self.core = core

    def state_outputs(self) -> dict:
        """The outputs that depend on the state only."""
        c = self.core
        return {"x_m": c.x_m, "v_mps": c.v_mps, "a_mps2": c.a_mps2}

    def sensor_outputs(self, inputs: Mapping[str, object]) -> dict:
        """The forward sensor's reading of the replayed vehicles, and the distance to the PV
        whatever its lane (raises ValueError for an invalid vehicle input)."""
        c = self.core
        s = c.sense(*vehicles(inputs))
        return {"gap_m": s.gap_m, "v_rel_mps": s.v_rel_mps, "ttc_s": s.ttc_s,
                "thw_s": s.thw_s, "has_target": s.has_target,
                "collision": c.collided or s.overlap,
                "pv_d_m": plant_core.bumper_distance_m(c.x_m, c.params.length_m,
                                                       inputs["pv_x_m"], inputs["pv_length_m"])}

    def outputs(self, inputs: Mapping[str, object]) -> dict:
        """Every output for the current state and these inputs."""
        return {**self.state_outputs(), **self.sensor_outputs(inputs)}

    def step(self, inputs: Mapping[str, object], step_size_s: float) -> None:
        """Advance the vehicle by one communication step under the command in ``inputs``."""
        self.core.step(inputs["a_cmd_mps2"], step_size_s, *vehicles(inputs))
