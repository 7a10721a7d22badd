"""`mil evaluate`: LSTM vs ANN vs MPC vs baselines on held-out events, over seeds."""
from __future__ import annotations

import argparse
from pathlib import Path

from mil.commands.train import add_training_arguments, train_config
from mil.errors import EXIT_FAIL, EXIT_OK, InputError

HELP = ("compare the predictors on held-out events (metrics.json + HTML report); exit code 1 "
        "when an acceptance check fails")


def add_arguments(parser) -> None:
    """The options of `mil evaluate` (the training options included)."""
    parser.add_argument("--out", default="reports/training",
                        help="output folder (default: %(default)s)")
    parser.add_argument("--seeds", default="0,1,2", help="comma-separated training seeds")
    parser.add_argument("--model", default="all",
                        help="comma-separated subset of lstm,ann,mpc,zero,constant_accel,idm")
    add_training_arguments(parser)
    parser.add_argument("--heldout", action=argparse.BooleanOptionalAction, default=True,
                        help="also score on the held-out generator settings (training.heldout; "
                             "built on first use, a few minutes) (default: %(default)s)")
    parser.add_argument("--heldout-dir", default="reports/heldout", metavar="DIR",
                        help="where the held-out sets are built and kept (default: %(default)s)")
    parser.add_argument("-j", "--jobs", type=int, default=0, metavar="N",
                        help="processes that train the nets and build the held-out sets side "
                             "by side, each net with --threads / N torch threads (default: "
                             "every core on a CPU, 1 on a GPU)")
    parser.add_argument("--checkpoints", default=None, metavar="DIR",
                        help="reuse <model>_seed<N>.pt from here instead of training")
    parser.add_argument("--model-cache", action=argparse.BooleanOptionalAction, default=True,
                        help="keep trained nets in the user cache folder, keyed by the hash of "
                             "their data and settings, and reuse them (MIL_CACHE=0 also turns "
                             "it off) (default: %(default)s)")


def run(args) -> int:
    """Train and compare the predictors; exit code 1 when an acceptance check fails."""
    from training.evaluate import ALL_MODELS, EvalConfig, format_table, run_evaluation

    try:
        seeds = [int(s) for s in args.seeds.split(",") if s.strip()]
    except ValueError:
        raise InputError(f"not a list of integers: {args.seeds!r}", field="--seeds") from None
    if args.jobs < 0:
        raise InputError(f"must be >= 1 (or 0: automatic), got {args.jobs}", field="--jobs")
    models = list(ALL_MODELS) if args.model == "all" else \
        [m.strip() for m in args.model.split(",") if m.strip()]
    cfg = EvalConfig(
        data_dir=Path(args.data), out_dir=Path(args.out), seeds=seeds, models=models,
        features=args.features, split_by=args.split,
        train=train_config(args),
        checkpoints_dir=Path(args.checkpoints) if args.checkpoints else None,
        heldout=args.heldout, heldout_dir=Path(args.heldout_dir),
        model_cache=args.model_cache, jobs=args.jobs,
        progress=not args.no_progress)
    metrics = run_evaluation(cfg)
    print(format_table(metrics))
    print(f"report: {Path(args.out) / 'index.html'}; metrics: {Path(args.out) / 'metrics.json'}")
    failed = [c["check"] for c in metrics["acceptance"] if not c["pass"]]
    return EXIT_FAIL if failed else EXIT_OK
