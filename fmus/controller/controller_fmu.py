"""FMI 2.0 co-simulation wrapper of the MPC ACC controller (delegates to controller_core).

Built by ``fmus/build.py`` into ``controller.fmu``; inside the FMU this file is
``mil_controller_fmu.py`` and imports the flat modules ``controller_core``,
``controller_adapter`` (inputs -> step -> outputs, shared with mil's in-process reference
loop) and ``mil_controller_fmi`` (a copy of ``fmus/fmi_base.py``). This file declares the
FMI variables and keeps the FMU's life cycle (parameters, tunables, state). The MPC is
solved once per ``doStep`` from the inputs at the step's start; the command is an output
after the step (one communication step of latency, like an ECU cycle). Variables:
docs/fmus.md.
"""
from __future__ import annotations

import operator

import controller_adapter as adapter
import controller_core
import mil_controller_fmi as fmi_base
from controller_adapter import N_REF, REF_NAMES, REF_STEP_S

_get_reference = operator.attrgetter(*REF_NAMES)  # one C call per step, not 30 getattr

#: MpcParams field -> (unit, description) exposed as FMI parameters.
PARAMETERS = {
    "ts_s": ("s", "MPC prediction step"),
    "sample_period_s": ("s", "the QP is re-solved at the first doStep at or after each multiple "
                        "of this, the command held in between (0: at every doStep)"),
    "time_gap_s": ("s", "desired time gap of the constant-time-gap spacing"),
    "standstill_m": ("m", "desired gap at standstill"),
    "safe_time_gap_s": ("s", "time gap of the soft safety constraint (ISO 15622 minimum)"),
    "safe_standstill_m": ("m", "standstill distance of the soft safety constraint"),
    "a_min_mps2": ("m/s2", "most negative command (ISO 15622: -3.5 m/s2)"),
    "a_max_mps2": ("m/s2", "largest command (ISO 15622: 2 m/s2 above 20 m/s)"),
    "jerk_max_mps3": ("m/s3", "limit on the change of command (ISO 15622: 2.5 m/s3)"),
    "tau_s": ("s", "actuator lag of the MPC's prediction model"),
    "v_set_mps": ("m/s", "driver's set speed"),
    "w_gap": ("1/m", "weight of the spacing error squared [1/m2]"),
    "w_v_rel": ("1", "weight of the relative speed squared [s2/m2]"),
    "w_speed": ("1", "weight of the set-speed error squared without target [s2/m2]"),
    "w_accel": ("1", "weight of the command squared [s4/m2]"),
    "w_jerk": ("1", "weight of the command change squared [s4/m2]"),
    "w_ref": ("1", "weight of the reference-tracking error squared [s4/m2] (use_ref)"),
    "w_slack_safety": ("1/m", "L1 penalty of violating the safety gap (exact penalty)"),
    "w_slack_speed": ("1", "L1 penalty of exceeding the set speed [s/m]"),
    "max_spacing_error_m": ("m", "a target farther than the desired gap plus this is planned "
                            "as if it were this far (keeps far targets from pulling the SV "
                            "beyond the set speed)"),
    "eps_abs": ("1", "absolute tolerance of the KKT check that labels a solution solved"),
    "eps_rel": ("1", "relative tolerance of the KKT check that labels a solution solved"),
}
#: Settings a driver changes while driving: FMI variability "tunable", applied at the next
#: doStep (the QP is rebuilt then, in tens of milliseconds; the warm start is kept).
TUNABLE = ("v_set_mps", "time_gap_s", "standstill_m")
INTEGER_PARAMETERS = {
    "horizon_steps": "number of MPC steps in the horizon (horizon = ts_s * horizon_steps)",
    "max_iter": "iteration limit of the active-set QP solver",
}
OUTPUTS = tuple(adapter.OUTPUT_START)


class MilController(fmi_base.DeclaredSlave):
    """The controller FMU: the MPC core behind FMI 2.0 co-simulation (variables: docs/fmus.md)."""
    description = ("Linear MPC adaptive cruise controller (constant time gap, ISO 15622 "
                   "limits, soft safety constraints, exact active-set QP solver, warm start)")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        defaults = controller_core.MpcParams()
        for name in (*PARAMETERS, *INTEGER_PARAMETERS):
            setattr(self, name, getattr(defaults, name))
        self.use_ref = False
        for name, value in {**adapter.INPUT_START, **adapter.OUTPUT_START}.items():
            setattr(self, name, value)

        d = self._decl = fmi_base.Declarations(self)
        for name, (unit, text) in PARAMETERS.items():
            d.parameter(name, text + (" (tunable)" if name in TUNABLE else ""), unit,
                        tunable=name in TUNABLE)
        for name, text in INTEGER_PARAMETERS.items():
            d.parameter(name, text, kind="integer")
        d.parameter("use_ref", "track the reference inputs a_ref_k when safe (the predictor's "
                    "human-like acceleration) (tunable)", kind="boolean", tunable=True)
        d.real_input("gap_m", "bumper-to-bumper gap to the target vehicle", "m")
        d.real_input("v_rel_mps", "target speed minus SV speed (positive: opening)", "m/s")
        d.real_input("v_mps", "SV speed", "m/s")
        d.real_input("a_mps2", "SV acceleration", "m/s2")
        d.boolean_input("has_target", "a target vehicle is present (else: set-speed control)")
        for k in range(1, N_REF + 1):
            d.real_input(f"a_ref_{k}", f"reference SV acceleration at t + {k * REF_STEP_S:.1f} s "
                         "(used when use_ref)", "m/s2")
        d.real_output("a_cmd_mps2", "acceleration command (maximum braking if fallback)",
                      "m/s2")
        d.integer_output("solver_status", "0 solved, 1 solved inaccurately (used), "
                         "2 failed (fallback)")
        d.real_output("solve_time_s", "wall time of this step's QP solve, 0 when the "
                      "command was held between samples", "s")
        d.boolean_output("fallback", "the solver failed and maximum braking was commanded")

        self._core: controller_core.MpcController | None = None
        self._adapter: adapter.ControllerAdapter | None = None
        self._core_params: tuple | None = None
        self._initialized = False
        self._time = 0.0

    # -- model description ------------------------------------------------------------------
    def to_xml(self, model_options=None):
        """pythonfmu's model description with units and ModelStructure added."""
        root = super().to_xml(model_options or {})
        no_feedthrough = {name: () for name in OUTPUTS}  # computed in doStep only
        return fmi_base.complete_model_description(root, self._decl.units, no_feedthrough,
                                                   no_feedthrough)

    # -- core ------------------------------------------------------------------------------
    def _ensure_core(self) -> None:
        if self._initialized:
            return
        names = (*PARAMETERS, *INTEGER_PARAMETERS)
        key = tuple(getattr(self, n) for n in names)
        if key != self._core_params:
            self._core = adapter.make_controller({n: getattr(self, n) for n in names})
            self._adapter = adapter.ControllerAdapter(self._core)
            self._core_params = key

    # -- FMI (C calls fmi_entry methods: errors logged, then fmi2Fatal; do_step: Discard) --
    # set_/get_* and terminate: fmi_base.DeclaredSlave
    @fmi_base.fmi_entry
    def exit_initialization_mode(self):
        """Build the MPC from the parameters and its solver calls."""
        self._ensure_core()
        self._core.prepare(bool(self.use_ref))
        self._initialized = True

    def _apply_tunables(self) -> None:
        p = self._core.params
        changes = {n: float(getattr(self, n)) for n in TUNABLE if getattr(self, n) != getattr(p, n)}
        if changes:
            self._core.update(**changes)
            self._core_params = tuple(getattr(self, n) for n in (*PARAMETERS, *INTEGER_PARAMETERS))
            self.log(f"settings changed at t={self._time:.3f} s: {changes}")
        if self.use_ref:
            self._core.prepare(True)  # no-op once built

    @fmi_base.fmi_step
    def do_step(self, current_time, step_size):
        """One MPC step from the inputs at the step's start (adapter: inputs -> step -> outputs)."""
        self._ensure_core()
        self._time = current_time
        self._apply_tunables()
        out = self._adapter.step(self.gap_m, self.v_rel_mps, self.v_mps, self.a_mps2,
                                 self.has_target, _get_reference(self) if self.use_ref else None,
                                 step_size)
        self.a_cmd_mps2, self.solver_status, self.solve_time_s, self.fallback = (
            out[name] for name in OUTPUTS)
        if self.fallback:
            self.log(f"MPC failed at t={current_time:.3f} s: maximum braking "
                     f"{self.a_cmd_mps2} m/s2 commanded", fmi_base.Fmi2Status.warning)
        return True

    # -- FMU state --------------------------------------------------------------------------

    @fmi_base.fmi_entry
    def _get_fmu_state(self):
        d = self._decl
        self._ensure_core()
        return {"vars": d.values(d.parameters + d.inputs + d.outputs),
                "core": self._core.get_state(), "initialized": self._initialized}

    @fmi_base.fmi_entry
    def _set_fmu_state(self, state):
        self._restore_vars(state)
        self._initialized = False
        self._ensure_core()
        self._core.set_state(state["core"])
        self._initialized = bool(state["initialized"])
