#!/usr/bin/env python3
"""Speed of the Python package (docs/python.md, "Speed"): medians of 5.

1. asmc.evaluate of a population of gain sets against asmc's C++ tuner, in
   gain sets (evaluations) per second on the same members (the default
   tuning problem: 16 members, 30 s runs, sat switching);
2. one run of paper-infinity by asmc.simulate, by the asmc process
   (`asmc simulate -q`, start-up included), and by a NumPy loop of the same
   model and controller (docs/equations.md sections 2-4).

    PYTHONPATH=build/release/python /usr/bin/python3 scripts/bench_python.py [--out FILE.md] [--quick]
"""

import argparse
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import asmc


def median_time(f, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def numpy_run(duration=30.0, ts=0.001):
    """The paper-infinity closed loop in NumPy: RK4 of the reduced wheel
    dynamics under a zero-order-hold ASMC torque, sign switching."""
    r, b, d = 0.1, 0.15, 0.5
    c = r / (2 * b)

    def inertia(m_c, m_w, I_zzc, I_zzw, I_yy):
        m, I = m_c + 2 * m_w, I_zzc + 2 * m_w * b * b + 2 * I_zzw
        h11, h12 = m * r * r / 4 + I * c * c + I_yy, m * r * r / 4 - I * c * c
        return np.array([[h11, h12], [h12, h11]])

    H = inertia(188, 5, 13.218, 0.010, 0.278)
    H_inv = np.linalg.inv(H)
    H0 = inertia(94, 5, 6.609, 0.010, 0.139)
    Fv, Fs = 0.5, 1.0
    lam, gamma, eps = np.array([1.0, 1.0]), np.array([3.0, 4.0]), np.array([0.02, 0.02])
    k_min, k_max, mu = np.array([10.0, 20.0]), np.array([20.0, 25.0]), np.array([15.0, 20.0])
    A, w = 1.5, 2 * np.pi / 30.0

    def f(s, tau):
        x, y, phi, th1, th2, w1, w2 = s
        v = r / 2 * (w1 + w2)
        omega = np.array([w1, w2])
        dw = H_inv @ (tau - Fv * omega - Fs * np.sign(omega))
        return np.array([v * np.cos(phi), v * np.sin(phi), c * (w1 - w2), w1, w2, dw[0], dw[1]])

    s = np.zeros(7)
    steps = int(round(duration / ts))
    err = np.zeros(steps)
    for n in range(steps):
        t = n * ts
        x, y, phi, _, _, w1, w2 = s
        Om = c * (w1 - w2)
        cp, sp = np.cos(phi), np.sin(phi)
        J = np.array([[r / 2 * cp - c * d * sp, r / 2 * cp + c * d * sp],
                      [r / 2 * sp + c * d * cp, r / 2 * sp - c * d * cp]])
        omega = np.array([w1, w2])
        yd = np.array([A * np.sin(w * t), A / 2 * np.sin(2 * w * t)])
        yd_dot = np.array([A * w * np.cos(w * t), A * w * np.cos(2 * w * t)])
        yd_ddot = np.array([-A * w * w * np.sin(w * t), -2 * A * w * w * np.sin(2 * w * t)])
        e = np.array([x + d * cp, y + d * sp]) - yd
        e_dot = J @ omega - yd_dot
        sl = e_dot + lam * e
        Jdw = np.array([-(r / 2) * sp * Om * (w1 + w2) - d * cp * Om * Om,
                        (r / 2) * cp * Om * (w1 + w2) - d * sp * Om * Om])
        k = np.clip(mu, k_min, k_max)
        u = -Jdw + yd_ddot - lam * e_dot - k * np.sign(sl)
        tau = H0 @ np.linalg.solve(J, u)
        mu = mu + ts * gamma * np.abs(sl) * np.sign(np.abs(sl) - eps)
        k1 = f(s, tau)
        k2 = f(s + ts / 2 * k1, tau)
        k3 = f(s + ts / 2 * k2, tau)
        k4 = f(s + ts * k3, tau)
        s = s + ts / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        err[n] = np.hypot(*e)
    return err


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="also write the table as markdown here")
    parser.add_argument("--quick", action="store_true", help="smaller runs (a check that it works)")
    args = parser.parse_args()
    asmc_binary = os.environ.get("ASMC_BINARY", os.path.join(os.path.dirname(__file__), "..", "build", "release",
                                                             "cli", "asmc"))
    repeat = 2 if args.quick else 5
    budget = 40 if args.quick else 200
    population = 16 if args.quick else 64
    rows = []

    # 1. The tuner's own rate, then evaluate on its members.
    rates = []
    for _ in range(repeat):
        doc = asmc.tune(budget=budget, seed=1, no_nested=True)
        rates.append(doc["evaluations_per_second"])
    tuner_rate = statistics.median(rates)
    free = [v for v in doc["variables"] if not v["fixed"]]
    names = [v["name"] for v in free]
    rng = np.random.default_rng(1)
    sets = np.array([[rng.uniform(*v["range"]) for v in free] for _ in range(population)])
    for ch in "12":  # k_min <= k_init <= k_max
        i0, i1, i2 = (names.index(k + ch) for k in ("k_min", "k_init", "k_max"))
        lo, hi = np.minimum(sets[:, i0], sets[:, i2]), np.maximum(sets[:, i0], sets[:, i2])
        sets[:, i0], sets[:, i2], sets[:, i1] = lo, hi, np.clip(sets[:, i1], lo, hi)
    t = median_time(lambda: asmc.evaluate(sets, variables=names, seed=1), repeat)
    eval_rate = population / t
    rows.append(("asmc tune (C++ tuner), evaluations/s", f"{tuner_rate:.1f}"))
    rows.append((f"asmc.evaluate, {population} sets a call, sets/s", f"{eval_rate:.1f} "
                 f"({100 * (eval_rate / tuner_rate - 1):+.1f} %)"))

    # 2. One run.
    t_py = median_time(lambda: asmc.simulate("paper-infinity"), repeat)
    log = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"asmc_bench_{os.getpid()}.csv")
    t_cli = median_time(lambda: subprocess.run([asmc_binary, "simulate", "-q", "--out", log], check=True), repeat)
    os.remove(log)
    duration = 3.0 if args.quick else 30.0
    t_np = median_time(lambda: numpy_run(duration), 1 if args.quick else 3) * (30.0 / duration)
    rows.append(("asmc.simulate('paper-infinity'), one 30 s run [ms]", f"{1e3 * t_py:.1f}"))
    rows.append(("asmc simulate -q --out run.csv, the process [ms]", f"{1e3 * t_cli:.1f}"))
    rows.append(("NumPy loop of the same model, median of 3 [ms]", f"{1e3 * t_np:.0f} ({t_np / t_py:.0f} x asmc.simulate)"))

    load = os.getloadavg()[0]
    table = ["| measure | median of 5 |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows]
    text = "\n".join(table) + f"\n\nOn {os.cpu_count()} cores, load average {load:.2f} at the end" + \
        (" (--quick: fewer repeats, shorter runs)" if args.quick else "") + ".\n"
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    sys.exit(main())
