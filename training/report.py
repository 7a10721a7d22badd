"""HTML training/evaluation report: one self-contained page, inline SVG, works offline.

Figures: training/validation RMSE per epoch (the study's Fig. 3), RMSE per horizon for
every model, and measured vs predicted SV acceleration on test events (Fig. 4).
"""
from __future__ import annotations

import html
import json
from pathlib import Path
from string import Template

import numpy as np

from training.dataset import EventSequence

COLORS = {"lstm": "#1f77b4", "ann": "#d62728", "mpc": "#9467bd", "zero": "#7f7f7f",
          "constant_accel": "#2ca02c", "idm": "#ff7f0e", "measured": "#000000"}
TEMPLATE = Path(__file__).with_name("report_template.html")
SEED_SHADES = {"lstm": ["#1f77b4", "#6baed6", "#08306b", "#4292c6"],
               "ann": ["#d62728", "#fc9272", "#67000d", "#ef3b2c"]}
STUDY_ACCURACY = {"lstm": 98.5, "ann": 79.25, "mpc": 92.6}  # Singh et al., as quoted


def _ticks(lo: float, hi: float, n: int = 5) -> list[float]:
    if hi <= lo:
        hi = lo + 1.0
    raw = (hi - lo) / n
    mag = 10 ** np.floor(np.log10(raw))
    step = min((m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw), default=raw)
    start = np.ceil(lo / step) * step
    # round() removes float noise; + 0.0 turns -0.0 into 0.0 for the labels.
    return [round(float(v), 10) + 0.0 for v in np.arange(start, hi + step * 1e-9, step)]


def line_chart(series: list[dict], title: str, xlabel: str, ylabel: str,
               width: int = 620, height: int = 300, log_y: bool = False) -> str:
    """SVG line chart; series: {label, x, y, color, dash?, marker?}. Escapes all text."""
    ml, mr, mt, mb = 60, 150, 28, 42
    pw, ph = width - ml - mr, height - mt - mb
    xs = np.concatenate([np.asarray(s["x"], float) for s in series]) if series else np.zeros(1)
    ys = np.concatenate([np.asarray(s["y"], float) for s in series]) if series else np.zeros(1)
    ok = np.isfinite(ys)
    xs, ys = xs[np.isfinite(xs)], ys[ok]
    x0, x1 = (float(xs.min()), float(xs.max())) if xs.size else (0.0, 1.0)
    y0, y1 = (float(ys.min()), float(ys.max())) if ys.size else (0.0, 1.0)
    if x1 <= x0:
        x1 = x0 + 1
    if y1 <= y0:
        y1 = y0 + 1
    pad = 0.05 * (y1 - y0)
    y0, y1 = y0 - pad, y1 + pad

    def sx(v):
        return ml + (v - x0) / (x1 - x0) * pw

    def sy(v):
        return mt + (1 - (v - y0) / (y1 - y0)) * ph

    e = html.escape
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
             f'viewBox="0 0 {width} {height}" role="img" aria-label="{e(title)}">',
             f'<text x="{ml}" y="16" font-size="13" font-weight="bold">{e(title)}</text>',
             f'<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="#999"/>']
    for t in _ticks(y0, y1):
        parts.append(f'<line x1="{ml}" x2="{ml + pw}" y1="{sy(t):.1f}" y2="{sy(t):.1f}" '
                     f'stroke="#eee"/><text x="{ml - 4}" y="{sy(t) + 4:.1f}" font-size="10" '
                     f'text-anchor="end">{t + 0.0:g}</text>')
    for t in _ticks(x0, x1):
        parts.append(f'<text x="{sx(t):.1f}" y="{mt + ph + 14}" font-size="10" '
                     f'text-anchor="middle">{t:g}</text>')
    parts.append(f'<text x="{ml + pw / 2}" y="{height - 8}" font-size="11" '
                 f'text-anchor="middle">{e(xlabel)}</text>')
    parts.append(f'<text x="14" y="{mt + ph / 2}" font-size="11" text-anchor="middle" '
                 f'transform="rotate(-90 14 {mt + ph / 2})">{e(ylabel)}</text>')
    for i, s in enumerate(series):
        x, y = np.asarray(s["x"], float), np.asarray(s["y"], float)
        good = np.isfinite(x) & np.isfinite(y)
        pts = " ".join(f"{sx(a):.1f},{sy(b):.1f}" for a, b in zip(x[good], y[good], strict=True))
        dash = f' stroke-dasharray="{s["dash"]}"' if s.get("dash") else ""
        parts.append(f'<polyline fill="none" stroke="{s["color"]}" stroke-width="1.6"{dash} '
                     f'points="{pts}"/>')
        ly = mt + 12 + 16 * i
        parts.append(f'<line x1="{ml + pw + 10}" x2="{ml + pw + 30}" y1="{ly}" y2="{ly}" '
                     f'stroke="{s["color"]}" stroke-width="2"{dash}/><text x="{ml + pw + 34}" '
                     f'y="{ly + 4}" font-size="10">{e(s["label"])}</text>')
    parts.append("</svg>")
    return "".join(parts)


def _curve_figures(curves: dict[str, dict[int, list[dict]]]) -> str:
    figs = []
    for model, by_seed in curves.items():
        series = []
        for n, (seed, hist) in enumerate(sorted(by_seed.items())):
            if not hist:
                continue
            shades = SEED_SHADES.get(model, [COLORS.get(model, "#17becf")])
            color = shades[n % len(shades)]
            ep = [h["epoch"] for h in hist]
            series.append({"label": f"train s{seed}", "x": ep,
                           "y": [h["train_rmse_mps2"] for h in hist], "color": color,
                           "dash": "4 3"})
            series.append({"label": f"val s{seed}", "x": ep,
                           "y": [h["val_rmse_mps2"] for h in hist], "color": color})
        if series:
            figs.append(line_chart(series, f"{model.upper()}: training and validation RMSE "
                                   "(Fig. 3)", "epoch", "RMSE [m/s²]"))
    return "\n".join(figs) or "<p>No training curves (checkpoints reused without history).</p>"


def _horizon_figure(metrics: dict) -> str:
    series = []
    for name, m in metrics["models"].items():
        keys = sorted(m["rmse_by_horizon_s"], key=float)
        series.append({"label": name, "x": [float(k) for k in keys],
                       "y": [m["rmse_by_horizon_s"][k]["mean"] for k in keys],
                       "color": COLORS.get(name, "#17becf")})
    return line_chart(series, "RMSE on held-out events per prediction horizon", "horizon [s]",
                      "RMSE [m/s²]")


def _example_figures(test_seqs: list[EventSequence], examples: dict, horizon_s: list[float],
                     n_events: int, dt_s: float) -> str:
    if not test_seqs:
        return ""
    picks = np.linspace(0, len(test_seqs) - 1, min(n_events, len(test_seqs))).astype(int)
    figs = []
    for h_target in (horizon_s[0], 1.0):
        j = int(np.argmin(np.abs(np.asarray(horizon_s) - h_target)))
        h = horizon_s[j]
        for i in picks:
            s = test_seqs[i]
            t = s.k * dt_s
            series = [{"label": "measured", "x": t, "y": s.raw["a_sv_mps2"],
                       "color": COLORS["measured"]}]
            for name in ("lstm", "ann", "constant_accel", "idm", "mpc"):
                if name in examples:
                    p = examples[name][i][:, j]
                    # A prediction made at t for t + h is drawn at t + h.
                    series.append({"label": f"{name} (+{h:g} s)", "x": t + h, "y": p,
                                   "color": COLORS[name],
                                   "dash": None if name == "lstm" else "5 3"})
            figs.append(line_chart(series, f"{s.event_id}: predicted {h:g} s ahead (Fig. 4)",
                                   "time from the lane change [s]", "SV acceleration [m/s²]"))
    return "\n".join(figs)


def _table(metrics: dict) -> str:
    keys = [k for k in ("0.04", "0.2", "0.5", "1.0", "2.0", "3.0")
            if k in next(iter(metrics["models"].values()))["rmse_by_horizon_s"]]
    e = html.escape
    head = "".join(f"<th>RMSE @{k} s</th>" for k in keys)
    rows = []
    for name, m in sorted(metrics["models"].items(), key=lambda kv: kv[1]["rmse"]["mean"]):
        def ms(d, f=".3f"):
            return f"{d['mean']:{f}} ± {d['std']:{f}}"
        study = STUDY_ACCURACY.get(name)
        cells = "".join(f"<td>{m['rmse_by_horizon_s'][k]['mean']:.3f}</td>" for k in keys)
        rows.append(f"<tr><td>{e(name)}</td><td>{ms(m['rmse'])}</td><td>{ms(m['mae'])}</td>"
                    f"<td>{ms(m['accuracy_pct'], '.2f')}</td><td>{study if study else '–'}</td>"
                    f"{cells}</tr>")
    return (f"<table><thead><tr><th>model</th><th>RMSE [m/s²]</th><th>MAE [m/s²]</th>"
            f"<th>accuracy [%]</th><th>study's accuracy [%]</th>{head}</tr></thead>"
            f"<tbody>{''.join(rows)}</tbody></table>")


def _event_table(metrics: dict) -> str:
    """Statistics over the held-out events (training/stats.py): CIs, paired differences,
    before/after the lane change, skill against persistence."""
    ev = metrics.get("event_statistics")
    if not ev:
        return ""
    e = html.escape
    keys = [k for k in ("0.04", "0.5", "1.0", "2.0", "3.0")
            if any(k in m.get("skill_by_horizon_s", {}) for m in ev["models"].values())]
    rows = []
    for name, m in sorted(ev["models"].items(), key=lambda kv: kv[1]["rmse"]):
        lo, hi = m["rmse_ci95"]
        d = ev["paired"].get(name)
        paired = "–" if d is None else (f"{d['rmse_diff']:+.3f} [{d['ci95'][0]:+.3f}, "
                                        f"{d['ci95'][1]:+.3f}]" + (" *" if d["significant"] else ""))
        skill = m.get("skill_by_horizon_s", {})
        cells = "".join(f"<td>{skill[k]:+.2f}</td>" if k in skill else "<td>–</td>" for k in keys)
        rows.append(f"<tr><td>{e(name)}</td><td>{m['rmse']:.3f} [{lo:.3f}, {hi:.3f}]</td>"
                    f"<td>{paired}</td><td>{_fmt3(m['rmse_before_lc'])}</td>"
                    f"<td>{_fmt3(m['rmse_after_lc'])}</td>{cells}</tr>")
    head = "".join(f"<th>skill @{k} s</th>" for k in keys)
    return (f"<h3>Over the {ev['n_events']} held-out events (bootstrap 95 % CI, "
            f"{ev['resamples']} resamples of events)</h3><table><thead><tr><th>model</th>"
            "<th>RMSE [CI]</th><th>LSTM − model (paired; * CI excludes 0)</th>"
            "<th>RMSE before LC</th><th>RMSE from LC</th>"
            f"{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"
            "<p>skill = 1 − RMSE / RMSE of persistence (the current acceleration held), per "
            "horizon; &gt; 0 beats persistence.</p>")


def _fmt3(x: float | None) -> str:
    return "–" if x is None else f"{x:.3f}"


def _acceptance(metrics: dict) -> str:
    e = html.escape
    items = [f"<li class='{'pass' if c['pass'] else 'fail'}'>{'PASS' if c['pass'] else 'FAIL'}"
             f": {e(c['check'])}" + (f" (fails at {e(', '.join(c['failing_horizons_s']))} s)"
                                    if c.get("failing_horizons_s") else "") + "</li>"
             for c in metrics["acceptance"]]
    items += [f"<li class='fail'>skipped {e(k)}: {e(v)}</li>" for k, v in metrics["skipped"].items()]
    return "<ul>" + "".join(items) + "</ul>"


def _condition_tables(metrics: dict) -> str:
    """The test split's subsets and every held-out condition: a table each, with checks."""
    e = html.escape
    parts = []
    blocks = [(f"Test split, {name} only", sub) for name, sub in metrics.get("subsets", {}).items()]
    blocks += [(f"Held-out {name}: {h['text']}", h) for name, h in
               metrics.get("heldout", {}).items()]
    for title, block in blocks:
        parts.append(f"<h3>{e(title)} ({block['n_events']} events)</h3>")
        if not block["models"]:
            parts.append("<p>no events</p>")
            continue
        parts.append(_table(block))
        parts.append(_acceptance({"acceptance": block["acceptance"], "skipped": {}}))
    return "".join(parts)


def _training_table(metrics: dict) -> str:
    e = html.escape
    rows = []
    for model, by_seed in metrics["training"].items():
        for seed, t in by_seed.items():
            secs = t.get("train_seconds")
            rows.append(f"<tr><td>{e(model)}</td><td>{e(seed)}</td><td>{t.get('epochs')}</td>"
                        f"<td>{t.get('best_epoch')}</td><td>{(secs or 0):.1f}</td>"
                        f"<td>{e(str(t.get('stop_reason')))}</td></tr>")
    return ("<table><thead><tr><th>model</th><th>seed</th><th>epochs</th><th>best epoch</th>"
            "<th>time [s]</th><th>stopped by</th></tr></thead><tbody>" + "".join(rows) +
            "</tbody></table>")


def write_report(path: Path, metrics: dict, curves: dict, test_seqs: list[EventSequence],
                 examples: dict, n_events: int = 4) -> Path:
    e = html.escape
    split = metrics["split"]
    page = Template(TEMPLATE.read_text()).substitute(
        title="mil: predictor training and evaluation",
        summary=e(f"{split['test']} held-out test events ({split['train']} train, "
                  f"{split['val']} validation; split by {split['by']}, seed {split['seed']}); "
                  f"seeds {metrics['seeds']}; features {', '.join(metrics['features'])}; "
                  f"data hash {metrics['data_hash']}"),
        accuracy=e(metrics["accuracy_definition"] +
                   f" (R = {metrics['measured_range_mps2']:.2f} m/s²)" +
                   ("" if metrics.get("zero_predictor_accuracy_pct") is None else
                    f"; the zero predictor scores {metrics['zero_predictor_accuracy_pct']:.1f} %")),
        table=_table(metrics) + _event_table(metrics),
        acceptance=_acceptance(metrics) + _condition_tables(metrics),
        horizon_figure=_horizon_figure(metrics),
        curves=_curve_figures(curves),
        examples=_example_figures(test_seqs, examples, metrics["horizon_s"], n_events, 0.04),
        training=_training_table(metrics),
        metrics_json=e(json.dumps({k: metrics[k] for k in ("seeds", "data_hash", "split")},
                                  indent=1)),
    )
    path.write_text(page)
    return path
