"""Tune the ASMC gains with SciPy's differential evolution through
asmc.evaluate, and compare with asmc's own tuner on the same members.

asmc.evaluate scores a whole population in one call (vectorized=True), on the
ensemble members asmc tune draws with the same config and seed, so the two
objectives compare like for like.

    python3 examples/python/scipy_tuning.py      (ASMC_EXAMPLE_QUICK=1: a short run)
"""

import os
import time

import numpy as np
from scipy.optimize import differential_evolution

import asmc

quick = os.environ.get("ASMC_EXAMPLE_QUICK") == "1"
problem = dict(set={"simulation.duration": 5 if quick else 30}, ensemble=4 if quick else 16, seed=1)
config = {"controller_type": "asmc", "search": {"budget": 40 if quick else 1500}}

# asmc's tuner on the problem: its gain file names the free variables and their ranges.
start = time.time()
builtin = asmc.tune(config=config, no_nested=True, **problem)
builtin_time = time.time() - start
free = [v for v in builtin["variables"] if not v["fixed"]]
names = [v["name"] for v in free]
bounds = [tuple(v["range"]) for v in free]


def feasible(sets):
    """ASMC's gain bounds hold k_min <= k_init <= k_max per channel (asmc's
    own tuner draws k_init as a fraction of that range): sort and clip."""
    sets = sets.copy()
    for ch in "12":
        i = {k: names.index(k + ch) for k in ("k_min", "k_init", "k_max") if k + ch in names}
        if "k_min" in i and "k_max" in i:
            lo, hi = np.minimum(sets[:, i["k_min"]], sets[:, i["k_max"]]), np.maximum(sets[:, i["k_min"]], sets[:, i["k_max"]])
            sets[:, i["k_min"]], sets[:, i["k_max"]] = lo, hi
            if "k_init" in i:
                sets[:, i["k_init"]] = np.clip(sets[:, i["k_init"]], lo, hi)
    return sets


scored = 0


def objective(population):  # SciPy passes the population as columns: shape (d, S)
    global scored
    scored += population.shape[1]
    return asmc.evaluate(feasible(population.T), variables=names, config=config, **problem).objective


start = time.time()
result = differential_evolution(objective, bounds, vectorized=True, updating="deferred", seed=1,
                                maxiter=2 if quick else 20, popsize=5 if quick else 10, polish=False, tol=0)
scipy_time = time.time() - start
check = asmc.evaluate(feasible(np.array([result.x])), variables=names, config=config, **problem).objective[0]

print(f"{len(names)} free variables: {', '.join(names)}")
print(f"asmc tune:              objective {builtin['objective']['value']:.6g} "
      f"({builtin['evaluations']} evaluations, {builtin_time:.1f} s)")
print(f"differential_evolution: objective {result.fun:.6g} ({scored} gain sets in {result.nfev} calls, "
      f"{scipy_time:.1f} s)")
print(f"  its set scored again on the same members: {check:.6g}")
