"""`mil evaluate`: LSTM vs ANN vs MPC vs baselines on held-out events, over seeds."""
from __future__ import annotations

import argparse

HELP = "compare the predictors on held-out events (metrics.json + HTML report)"


def add_arguments(parser) -> None:
    parser.add_argument("--data", default="training/data",
                        help="folder with events.csv + features.csv (default: %(default)s)")
    parser.add_argument("--out", default="reports/training",
                        help="output folder (default: %(default)s)")
    parser.add_argument("--seeds", default="0,1,2", help="comma-separated training seeds")
    parser.add_argument("--model", default="all",
                        help="comma-separated subset of lstm,ann,mpc,zero,constant_accel,idm")
    parser.add_argument("--features", default="relative",
                        help="feature set: 'relative' (default), 'study', or comma-separated names")
    parser.add_argument("--split", default="event", choices=("event", "recording"))
    parser.add_argument("--lr", type=float, default=1e-4)
    parser.add_argument("--batch-size", type=int, default=16)
    parser.add_argument("--max-epochs", type=int, default=300)
    parser.add_argument("--patience", type=int, default=5)
    parser.add_argument("--max-minutes", type=float, default=None,
                        help="wall-clock cap per training run")
    parser.add_argument("--device", default="auto", choices=("auto", "cpu", "cuda"))
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--checkpoints", default=None, metavar="DIR",
                        help="reuse <model>_seed<N>.pt from here instead of training")
    parser.add_argument("--residual", action=argparse.BooleanOptionalAction, default=True,
                        help="predict the change from the current acceleration "
                             "(default: %(default)s)")
    parser.add_argument("--crop-frames", type=int, default=None,
                        help="max random start offset of training sequences (default: a "
                             "third of the shortest; 0 lets the LSTM learn the window clock)")
    parser.add_argument("--no-progress", action="store_true")


def run(args) -> int:
    from pathlib import Path

    from mil.errors import InputError
    from training.evaluate import ALL_MODELS, EvalConfig, format_table, run_evaluation
    from training.train import TrainConfig

    try:
        seeds = [int(s) for s in args.seeds.split(",") if s.strip()]
    except ValueError:
        raise InputError(f"not a list of integers: {args.seeds!r}", field="--seeds") from None
    models = list(ALL_MODELS) if args.model == "all" else \
        [m.strip() for m in args.model.split(",") if m.strip()]
    cfg = EvalConfig(
        data_dir=Path(args.data), out_dir=Path(args.out), seeds=seeds, models=models,
        features=args.features, split_by=args.split,
        train=TrainConfig(lr=args.lr, batch_size=args.batch_size, max_epochs=args.max_epochs,
                          patience=args.patience, device=args.device, threads=args.threads,
                          max_minutes=args.max_minutes, residual=args.residual,
                          crop_frames=args.crop_frames),
        checkpoints_dir=Path(args.checkpoints) if args.checkpoints else None,
        progress=not args.no_progress)
    metrics = run_evaluation(cfg)
    print(format_table(metrics))
    print(f"report: {Path(args.out) / 'index.html'}; metrics: {Path(args.out) / 'metrics.json'}")
    return 0
