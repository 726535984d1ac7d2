#!/usr/bin/env python3
"""Leave-one-log-out held-out prediction on the ten Husky FLOORING runs.

Each run is held out in turn; `asmc identify` fits the other nine with a
method and scores the k-step-ahead prediction of the held-out run at 1, 3,
10 and 30 samples against holding the last measured speed. Writes a
markdown table of the fit % over the ten folds (median, range) and how many
folds beat persistence.

    scripts/husky_lolo.py build/release/cli/asmc results/identification/husky-lolo.md
"""

import json
import pathlib
import statistics
import subprocess
import sys
import tempfile

RUNS = [f"data/borealtc-husky/FLOORING/pro_{k:02d}.csv" for k in range(10)]
HORIZONS = [1, 3, 10, 30]
METHODS = [
    ("default (equation error, then output error)", []),
    ("equation error", ["--method", "ee"]),
    ("equation error, H_diff = 2.3 (the README's chain)", ["--method", "ee", "--fix", "H_diff=2.3"]),
    ("prediction error, H = 3", ["--method", "pe", "--horizon", "3"]),
    ("prediction error, H = 10", ["--method", "pe", "--horizon", "10"]),
    ("prediction error, H = 30", ["--method", "pe", "--horizon", "30"]),
]


def fold(asmc, extra, held, out):
    train = [r for r in RUNS if r != held]
    command = [asmc, "identify", *train, "--config", "scenarios/identify/husky.yaml", "--validate-on", held,
               "--horizons", ",".join(map(str, HORIZONS)), "--spread", "none", "-q", "--out", str(out), *extra]
    subprocess.run(command, check=True)
    pooled = json.loads(out.read_text())["prediction"]["pooled"]
    return [(p["fit_percent"], p["persistence_fit_percent"]) for p in pooled]


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: husky_lolo.py ASMC OUT.md")
    asmc, target = sys.argv[1], pathlib.Path(sys.argv[2])
    rows = []
    persistence = None
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "params.json"
        for name, extra in METHODS:
            folds = [fold(asmc, extra, held, out) for held in RUNS]
            model = [[f[h][0] for f in folds] for h in range(len(HORIZONS))]
            persistence = [[f[h][1] for f in folds] for h in range(len(HORIZONS))]
            beats = [sum(f[h][0] is not None and f[h][0] > f[h][1] for f in folds) for h in range(len(HORIZONS))]
            rows.append((name, model, beats))

    def cell(values):
        # A prediction that diverges has no fit %: counted apart.
        finite = [v for v in values if v is not None]
        text = f"{statistics.median(finite):.1f} ({min(finite):.1f} to {max(finite):.1f})" if finite else "-"
        lost = len(values) - len(finite)
        return text + (f", {lost} diverged" if lost else "")

    lines = [
        "# Husky FLOORING runs: leave-one-log-out held-out prediction",
        "",
        "Each of the ten runs held out in turn, the model fitted on the other nine (`--spread none`), the",
        "held-out run predicted k samples ahead (6.5 Hz: 1 sample = 0.154 s) from the measured speed.",
        "Fit % over the ten folds: median (range); 'beats' counts the folds where the model's fit exceeds",
        "holding the last measured speed. Made by `scripts/husky_lolo.py build/release/cli/asmc " + str(target) + "`.",
        "",
        "| method | " + " | ".join(f"{h} sample{'s' if h > 1 else ''}" for h in HORIZONS) + " | beats persistence |",
        "|---|" + "---|" * (len(HORIZONS) + 1),
    ]
    for name, model, beats in rows:
        lines.append(f"| {name} | " + " | ".join(cell(v) for v in model) + " | " +
                     " / ".join(f"{b}" for b in beats) + " of 10 |")
    lines.append("| holding the last speed | " + " | ".join(cell(v) for v in persistence) + " | - |")
    target.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
