"""The distribution of the tail tracking error over an ensemble, for two gain
sets on the same members: the paper's gains and a set tuned by asmc.

    python3 examples/python/tail_error_figure.py   -> tail_error.png
"""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import asmc  # noqa: E402

quick = os.environ.get("ASMC_EXAMPLE_QUICK") == "1"
problem = dict(set={"simulation.duration": 5 if quick else 30}, seed=11, ensemble=20 if quick else 300)
tuned = asmc.tune(set=problem["set"], budget=30 if quick else 600, ensemble=4 if quick else 16, seed=1)
paper = asmc.tune(set=problem["set"], budget=1, ensemble=1, seed=1, no_nested=True)  # the scenario's gains: the start
ev = asmc.evaluate([paper, tuned], **problem)
tail_mm = ev.metrics["tail_rms"] * 1e3

fig, ax = plt.subplots(figsize=(7, 4))
bins = np.linspace(0.0, np.percentile(tail_mm, 99), 30)
for row, label in zip(tail_mm, ["first evaluation of the search", "tuned by asmc"]):
    ax.hist(row, bins=bins, alpha=0.6, label=f"{label} (median {np.median(row):.3g} mm)")
ax.set_xlabel("tail RMS tracking error [mm]")
ax.set_ylabel("members")
ax.set_title(f"{len(ev.members)} members, common random numbers")
ax.legend()
fig.tight_layout()
fig.savefig("tail_error.png", dpi=120)
for row, label in zip(tail_mm, ["start", "tuned"]):
    print(f"{label}: median {np.median(row):.4g} mm, 90th percentile {np.percentile(row, 90):.4g} mm, "
          f"worst {row.max():.4g} mm")
print("wrote tail_error.png")
