"""The fallback-selection set and rule (training/fallback_selection.py)."""
from __future__ import annotations

from training import fallback_selection as fs
from training.heldout import CONDITIONS


def _seed(c) -> str:
    return c.synth[c.synth.index("--seed") + 1]


def test_selection_set_shares_no_seed_with_training_scenarios_or_heldout():
    seeds = [_seed(c) for c in fs.SELECTION_CONDITIONS]
    assert len(set(seeds)) == len(seeds)
    assert not set(seeds) & ({_seed(c) for c in CONDITIONS} | {"2026", "2027"})
    assert not {c.name for c in fs.SELECTION_CONDITIONS} & {c.name for c in CONDITIONS}


def _scores(rmse_all: float, by_h: list[float]) -> dict:
    return {"all": {"rmse": rmse_all, "sq_sum": rmse_all ** 2 * 100, "n_pairs": 100,
                    "rmse_by_horizon": by_h}}


def _results(sel: dict[str, tuple[float, list[float]]], val: dict[str, float]) -> dict:
    models = {c: _scores(*v) for c, v in sel.items()}
    models["persistence_predictor"] = _scores(1.0, [0.1, 1.0])
    return {"selection": {"cond": {"models": models}},
            "validation": {"models": {c: _scores(v, [v, v]) for c, v in val.items()}}}


def test_rule_picks_the_lowest_eligible_and_keeps_the_current_without_a_clear_gain():
    base = {c: (0.80, [0.1, 0.8]) for c in fs.CANDIDATES}
    val = {c: 0.5 for c in fs.CANDIDATES}
    # decay lowest; zero lower still but 30 % above persistence at the first horizon
    sel = {**base, "decay": (0.70, [0.1, 0.7]), "zero": (0.60, [0.13, 0.6])}
    ch = fs.choose(_results(sel, val))
    assert ch["chosen"] == "decay"
    assert not ch["candidates"]["zero"]["eligible"]
    assert ch["candidates"]["zero"]["bar_failures"] == ["cond@0"]
    # worse on validation by more than the tolerance: not eligible
    ch = fs.choose(_results(sel, {**val, "decay": 0.51}))
    assert ch["chosen"] == "persistence" and not ch["candidates"]["decay"]["eligible"]
    # less than 1 % better: the current fallback stays
    ch = fs.choose(_results({**base, "decay": (0.795, [0.1, 0.795])}, val))
    assert ch["best_eligible"] == "decay" and ch["chosen"] == "persistence"
    # a bar the current fallback fails too does not disqualify
    sel = {**base, "persistence": (0.80, [0.12, 0.8]), "decay": (0.70, [0.12, 0.7])}
    assert fs.choose(_results(sel, val))["chosen"] == "decay"
