"""Synthetic highD-format recordings: the microscopic traffic model (:mod:`.traffic`) and
the recording assembly and writer (:mod:`.recording`), behind `mil synth`."""
from __future__ import annotations

from mil.synth.recording import (
    DENSITY_FLOW_VEH_PER_H,
    FRAME_RATE_HZ,
    GENERATOR_VERSION,
    INJECTED_COLUMNS,
    INJECTED_CUTINS_FILE,
    REJECTED_CUTINS_FILE,
    SynthConfig,
    SyntheticRecording,
    assemble_recording,
    compute_neighbours,
    generate_recording,
    synthesize,
)

__all__ = ["DENSITY_FLOW_VEH_PER_H", "FRAME_RATE_HZ", "GENERATOR_VERSION", "INJECTED_COLUMNS",
           "INJECTED_CUTINS_FILE", "REJECTED_CUTINS_FILE", "SynthConfig", "SyntheticRecording",
           "assemble_recording", "compute_neighbours", "generate_recording", "synthesize"]
