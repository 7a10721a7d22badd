"""`mil extract HIGHD_DIR --out DIR`: aggressive cut-ins -> events, features, scenarios."""
from __future__ import annotations

import argparse
import re
import warnings
from pathlib import Path

from mil.cutins.settings import DEFAULT_WINDOW_AFTER, DEFAULT_WINDOW_BEFORE, CutinThresholds
from mil.errors import MilDeprecationWarning, Problem, ValidationError

HELP = "find aggressive cut-ins in highD(-format) recordings; write events, features, scenarios"

# CLI flag -> CutinThresholds field (defaults and their sources: mil.cutins.settings.CutinThresholds)
_THRESHOLDS = {
    "max_thw_s": (float, "max THW of the SV to the PV at the lane change [s]"),
    "min_sv_decel_mps2": (float, "min strongest SV deceleration after the lane change [m/s^2]"),
    "decel_window_s": (float, "window after the lane change for that deceleration [s]"),
    "min_frames_before": (int, "frames both vehicles must be observed before the lane change"),
    "min_frames_after": (int, "frames both vehicles must be observed after the lane change"),
    "min_pv_in_lane_frames": (int, "frames the PV must stay in the SV's lane"),
    "min_gap_m": (float, "min bumper-to-bumper gap at the lane change [m]"),
    "max_gap_m": (float, "max gap at the lane change [m] (default: no bound)"),
    "max_ttc_s": (float, "max TTC at the lane change [s] (default: no bound)"),
    "min_v_sv_mps": (float, "min SV speed at the lane change [m/s]"),
}


def _id_list(text: str) -> list[int]:
    ids = []
    try:
        for part in text.replace(" ", "").split(","):
            if "-" in part:
                a, b = (int(x) for x in part.split("-", 1))
                ids += list(range(a, b + 1))
            elif part:
                ids.append(int(part))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a list of recording ids (e.g. 1,2,5 or 1-3)") from None
    return ids


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of `mil extract`: outputs, windows, cut-in thresholds, scenarios."""
    parser.add_argument("highd_dir", metavar="HIGHD_DIR", help="folder with XX_tracks.csv, ...")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="output folder (events.csv, features.csv, extract.json, scenarios/)")
    parser.add_argument("--scenarios-dir", metavar="D",
                        help="where the scenarios go (default DIR/scenarios)")
    parser.add_argument("--no-scenarios", action="store_true", help="write no scenarios")
    parser.add_argument("--window-before", type=int, default=DEFAULT_WINDOW_BEFORE, metavar="N",
                        help=f"features.csv frames before the lane change (default "
                             f"{DEFAULT_WINDOW_BEFORE}; the study used 40)")
    parser.add_argument("--window-after", type=int, default=DEFAULT_WINDOW_AFTER, metavar="N",
                        help=f"features.csv frames after (default {DEFAULT_WINDOW_AFTER})")
    parser.add_argument("--car-following", type=int, default=0, metavar="N",
                        help="also write up to N ordinary car-following windows per recording "
                             "(training data beyond cut-ins; ids cf_...; default 0)")
    parser.add_argument("--car-following-window", type=int, default=201, metavar="F",
                        help="frames per car-following window (default 201 = 8 s)")
    parser.add_argument("--car-following-seed", type=int, default=0, metavar="K",
                        help="seed of the draw of car-following windows (default 0)")
    parser.add_argument("--recordings", type=_id_list, metavar="IDS",
                        help="only these recordings, e.g. 1,2,5 or 1-3 (default all)")
    defaults = CutinThresholds()
    g = parser.add_argument_group("cut-in thresholds (mil.cutins.settings.CutinThresholds)")
    for name, (typ, text) in _THRESHOLDS.items():
        # default None: "not given", so that only the flags given override the defaults
        shown = text if "default" in text else f"{text} (default {getattr(defaults, name)})"
        g.add_argument("--" + name.replace("_", "-"), type=typ, default=None, metavar="X",
                       help=shown)
    s = parser.add_argument_group("scenarios")
    s.add_argument("--scenario-before-s", type=float, default=4.0, metavar="S",
                   help="scenario start before the lane change [s] (default 4.0)")
    s.add_argument("--scenario-after-s", type=float, default=12.0, metavar="S",
                   help="scenario end after the lane change [s] (default 12.0)")
    s.add_argument("--system", default="lstm_mpc", metavar="NAME",
                   help="the system the scenarios name (their `system:` field)")
    s.add_argument("--controller", dest="old_system_flag", help=argparse.SUPPRESS)  # old name
    s.add_argument("--source-kind", choices=("synthetic", "highd"),
                   help="provenance kind (default: synthetic if HIGHD_DIR has "
                        "injected_cutins.csv, else highd)")
    s.add_argument("--dataset", help="provenance text for source.dataset (default HIGHD_DIR)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--no-cache", action="store_true",
                        help="do not use the parsed-recording cache ($MIL_CACHE_DIR/highd, "
                        "default ~/.cache/mil/highd; see docs/highd.md)")


def run(args) -> int:
    """Extract the cut-ins and write events, features and scenarios; the exit code."""
    from mil.cutins.extract import INJECTED_FILE, extract  # pandas: only when extracting
    from mil.cutins.scenarios import ScenarioOptions

    if args.old_system_flag is not None:
        warnings.warn(MilDeprecationWarning("--controller is deprecated, use --system (it names "
                                            "the system the scenarios run under)"), stacklevel=2)
        args.system = args.old_system_flag
    overrides = {k: getattr(args, k) for k in _THRESHOLDS if getattr(args, k) is not None}
    criteria = CutinThresholds(**overrides)
    problems = criteria.problems(source="command line")
    for name in ("scenario_before_s", "scenario_after_s"):
        v = getattr(args, name)
        if not v >= 0 or v > 600:
            problems.append(Problem("command line", "--" + name.replace("_", "-"), f"is {v}",
                                    "seconds in [0, 600]"))
    if not re.match(r"^[a-z0-9_]+$", args.system):
        problems.append(Problem("command line", "--system", f"is {args.system!r}",
                                "a system name such as mpc, lstm, lstm_mpc, human"))
    if problems:
        raise ValidationError(problems)
    folder = Path(args.highd_dir)
    kind = args.source_kind or ("synthetic" if (folder / INJECTED_FILE).is_file() else "highd")
    options = ScenarioOptions(before_s=args.scenario_before_s, after_s=args.scenario_after_s,
                              system=args.system, source_kind=kind,
                              dataset=args.dataset or str(folder))
    result = extract(folder, args.out, scenarios_dir=args.scenarios_dir, criteria=criteria,
                     window_before=args.window_before, window_after=args.window_after,
                     scenario_options=options, recordings=args.recordings,
                     with_scenarios=not args.no_scenarios, progress=not args.no_progress,
                     cache=not args.no_cache, car_following=args.car_following,
                     car_following_window=args.car_following_window,
                     car_following_seed=args.car_following_seed)
    scen = args.scenarios_dir or str(Path(args.out) / "scenarios")
    print(f"{len(result.events)} cut-ins in {len(result.recordings)} recording(s) "
          f"({result.n_track_rows} track rows): {Path(args.out) / 'events.csv'}, "
          f"{Path(args.out) / 'features.csv'} ({len(result.features)} rows)"
          + ("" if args.no_scenarios else f", {len(result.scenarios)} scenarios in {scen}")
          + (f"; {len(result.following_events)} car-following windows"
             if args.car_following else ""))
    truth_path = folder / INJECTED_FILE
    if truth_path.is_file():  # synthetic data: say how the detection compares to the truth
        import pandas as pd

        from mil.cutins.match import KEYS, match_cutins

        truth = pd.read_csv(truth_path)
        if set(KEYS + ["lane_change_frame"]) <= set(truth.columns):
            m = match_cutins(result.events, truth[truth["recording_id"].isin(result.recordings)])
            print(f"vs {truth_path}: recall {m.recall:.3f}, precision {m.precision:.3f} "
                  f"({m.true_positives} found, {m.false_negatives} missed, "
                  f"{m.false_positives} not injected; match: same SV/PV, +-25 frames)")
    return 0
