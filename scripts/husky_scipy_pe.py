#!/usr/bin/env python3
"""A SciPy yardstick for identify's k-step prediction-error fit on the Husky FLOORING runs.

The wheel model identify fits with scenarios/identify/husky.yaml (base
parametrisation, m_c a = 0, no offsets, Coulomb law tanh(omega / 0.1)):

    H omega_dot = tau - F_v omega - F_s tanh(omega / w),  H = [[h11, h12], [h12, h11]],
    H_sum = h11 + h12,  H_diff = h11 - h12  (bounds as in husky.yaml: H_diff <= 1e5),

fitted here on its h-step-ahead prediction error (segments of h samples, each
simulated by RK4 from the measured speeds at its start, with as many steps per
sample as identify takes) by scipy.optimize.least_squares (trust-region
reflective, finite-difference Jacobian) from six starts spread over the
inertias. Each run is left out in turn: the other nine are fitted, by SciPy and
by `asmc identify --method pe --horizon h`, and the held-out run is predicted
1, 3, 10 and 30 samples ahead by both fits and by holding the last measured
speed, all three scored by the same code below (the tool's own figures for
its fit are checked against it). Writes a markdown table.

    scripts/husky_scipy_pe.py build/release/cli/asmc results/identification/husky-scipy.md
"""

import json
import math
import pathlib
import statistics
import subprocess
import sys
import tempfile

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

RUNS = [f"data/borealtc-husky/FLOORING/pro_{k:02d}.csv" for k in range(10)]
HORIZONS = [1, 3, 10, 30]
FITTED = [10, 30]          # the prediction horizons fitted
R = 0.13                   # wheel radius [m] (husky.yaml)
WIDTH = 0.1                # Coulomb smoothing [rad/s]
TORQUE_PER_AMP = 0.044 * 78.71 * 0.7
BIAS = 0.59                # A
LOWER = np.array([1e-9, 1e-9, 0.0, 0.0, 0.0, 0.0])        # H_sum, H_diff, F_v1, F_v2, F_s1, F_s2
UPPER = np.array([np.inf, 1e5, np.inf, np.inf, np.inf, np.inf])
STARTS = [[s, d, 1.0, 1.0, 5.0, 5.0] for s in (2.0, 50.0, 1000.0) for d in (2.0, 100.0)]
NAMES = ["H_sum", "H_diff", "F_v1", "F_v2", "F_s1", "F_s2"]


def load(path):
    """omega [n, 2] in rad/s and tau [n, 2] in N m, wheel 1 the right side, as identify reads it."""
    d = pd.read_csv(path)
    dt = float(np.median(np.diff(d["time"].to_numpy())))
    omega = np.stack([d["velR"].to_numpy(), d["velL"].to_numpy()], axis=1) / R
    tau = TORQUE_PER_AMP * (np.stack([d["curR"].to_numpy(), d["curL"].to_numpy()], axis=1) - BIAS)
    for i in range(2):  # unsigned current: signed by the direction of motion, at rest by the nearest motion
        sign = np.zeros(len(omega))
        last = 0.0
        for k, w in enumerate(omega[:, i]):
            if abs(w) > 1e-9:
                last = 1.0 if w > 0 else -1.0
            sign[k] = last
        nxt = 0.0
        for k in range(len(omega) - 1, -1, -1):
            w = omega[k, i]
            if abs(w) > 1e-9:
                nxt = 1.0 if w > 0 else -1.0
            if sign[k] == 0.0:
                sign[k] = nxt if nxt != 0.0 else 1.0
        tau[:, i] *= sign
    return dt, omega, tau


def substeps(theta, dt):
    """identify's StableSubsteps: RK4 steps per sample that keep the integration stable."""
    h_min = min(theta[0], theta[1])
    if not h_min > 0:
        return 500
    slope = max(abs(theta[2]) + abs(theta[4]) / WIDTH, abs(theta[3]) + abs(theta[5]) / WIDTH)
    return int(min(max(math.ceil(dt * slope / h_min / 2.0), 1), 500))


def accel(theta, w, tau):
    s, d = theta[0], theta[1]
    f = tau - theta[2:4] * w - theta[4:6] * np.tanh(w / WIDTH)
    # H^-1 f by the two modes: the sum mode has inertia H_sum, the difference H_diff.
    plus, minus = (f[:, 0] + f[:, 1]) / s, (f[:, 0] - f[:, 1]) / d
    return np.stack([0.5 * (plus + minus), 0.5 * (plus - minus)], axis=1)


def simulate(theta, w0, taus, dt):
    """From the speeds w0 [N, 2], the torques taus [N, h, 2] held per sample: speeds [N, h, 2] after 1..h samples."""
    m = substeps(theta, dt)
    step = dt / m
    w = w0.copy()
    out = np.empty_like(taus)
    for k in range(taus.shape[1]):
        u = taus[:, k, :]
        for _ in range(m):
            k1 = accel(theta, w, u)
            k2 = accel(theta, w + 0.5 * step * k1, u)
            k3 = accel(theta, w + 0.5 * step * k2, u)
            k4 = accel(theta, w + step * k3, u)
            w = w + step / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
        out[:, k, :] = w
    return out


def windows(omega, tau, h, stride):
    """Starts every `stride` samples with h samples after them: start speeds, torques, targets."""
    starts = np.arange(0, len(omega) - h, stride)
    index = starts[:, None] + np.arange(h)[None, :]
    return omega[starts], tau[index], omega[index + 1]


def fit(logs, h):
    """The h-step prediction-error fit of the logs, the lowest cost over the starts."""
    dt = logs[0][0]
    parts = [windows(o, t, h, h) for _, o, t in logs]
    w0 = np.concatenate([p[0] for p in parts])
    taus = np.concatenate([p[1] for p in parts])
    target = np.concatenate([p[2] for p in parts])

    def residual(theta):
        r = (simulate(theta, w0, taus, dt) - target).ravel()
        return np.where(np.isfinite(r), r, 1e6)

    best = None
    for start in STARTS:
        res = least_squares(residual, np.clip(start, LOWER, UPPER), bounds=(LOWER, UPPER), method="trf",
                            x_scale="jac", max_nfev=400)
        if best is None or res.cost < best.cost:
            best = res
    return best.x, best.cost


def scores(theta, log):
    """Fit % of the held-out log predicted k samples ahead from every sample (both wheels pooled), and persistence's."""
    dt, omega, tau = log
    longest = max(HORIZONS)
    n = len(omega)
    starts = np.arange(0, n - 1)
    index = np.minimum(starts[:, None] + np.arange(longest)[None, :], n - 1)
    ahead = simulate(theta, omega[starts], tau[index], dt) if theta is not None else None
    out = []
    for k in HORIZONS:
        t = np.arange(k, n)
        sst = sum(((omega[t, i] - omega[t, i].mean()) ** 2).sum() for i in range(2))
        if theta is None:
            sse = ((omega[t] - omega[t - k]) ** 2).sum()
        else:
            sse = ((omega[t] - ahead[t - k, k - 1]) ** 2).sum()
        out.append(100.0 * (1.0 - math.sqrt(sse / sst)) if np.isfinite(sse) else float("-inf"))
    return out


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: husky_scipy_pe.py ASMC OUT.md")
    asmc, target = sys.argv[1], pathlib.Path(sys.argv[2])
    logs = [load(r) for r in RUNS]
    rows = {}
    checked = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "params.json"
        for h in FITTED:
            for k, held in enumerate(RUNS):
                train = [logs[j] for j in range(len(RUNS)) if j != k]
                theta, _ = fit(train, h)
                command = [asmc, "identify", *[r for r in RUNS if r != held], "--config",
                           "scenarios/identify/husky.yaml", "--validate-on", held, "--method", "pe", "--horizon",
                           str(h), "--horizons", ",".join(map(str, HORIZONS)), "--spread", "none", "-q", "--out",
                           str(out)]
                subprocess.run(command, check=True)
                params = json.loads(out.read_text())
                tool = np.array([params["parameters"][name]["value"] for name in NAMES])
                mine = scores(tool, logs[k])
                # The tool's own held-out figures for its fit: this scorer must agree with them.
                pooled = [p["fit_percent"] for p in params["prediction"]["pooled"]]
                checked = max(checked, max(abs(a - b) for a, b in zip(mine, pooled) if b is not None))
                rows.setdefault(f"SciPy least_squares, h = {h}", []).append(scores(theta, logs[k]))
                rows.setdefault(f"identify --method pe --horizon {h}", []).append(mine)
                if h == FITTED[0]:
                    rows.setdefault("holding the last speed", []).append(scores(None, logs[k]))
    if checked > 0.05:
        sys.exit(f"the scorer disagrees with identify's own figures by {checked:.3f} points")

    def cell(values):
        return f"{statistics.median(values):.1f} ({min(values):.1f} to {max(values):.1f})"

    lines = [
        "# Husky FLOORING runs: identify's k-step fit against a SciPy least-squares fit of the same model",
        "",
        "Each run held out in turn, the model fitted on the other nine on its h-step prediction error by",
        "`scipy.optimize.least_squares` (six starts) and by `asmc identify --method pe --horizon h`, the",
        "held-out run predicted k samples ahead (6.5 Hz) by both and by holding the last speed, all scored by",
        "the same code (which agrees with identify's own figures to " + f"{checked:.3f}" + " points). Fit % over the",
        "ten folds: median (range). Made by `scripts/husky_scipy_pe.py build/release/cli/asmc " + str(target) + "`.",
        "",
        "| fit | " + " | ".join(f"{k} sample{'s' if k > 1 else ''}" for k in HORIZONS) + " |",
        "|---|" + "---|" * len(HORIZONS),
    ]
    for name, folds in rows.items():
        lines.append(f"| {name} | " + " | ".join(cell([f[j] for f in folds]) for j in range(len(HORIZONS))) + " |")
    lines.append("")
    for h in FITTED:
        ours, theirs = rows[f"identify --method pe --horizon {h}"], rows[f"SciPy least_squares, h = {h}"]
        wins = [sum(a[j] >= b[j] - 0.05 for a, b in zip(ours, theirs)) for j in range(len(HORIZONS))]
        worst = [max(b[j] - a[j] for a, b in zip(ours, theirs)) for j in range(len(HORIZONS))]
        lines.append(f"h = {h}: identify's fit at least the SciPy fit's (to 0.05 points) in " +
                     " / ".join(map(str, wins)) + " of 10 folds at " + " / ".join(map(str, HORIZONS)) +
                     " samples; at worst " + " / ".join(f"{max(w, 0.0):.2f}" for w in worst) + " points below it.")
    target.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
