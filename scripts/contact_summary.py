#!/usr/bin/env python3
"""Tables and the figure of results/contact/ from its validation reports.

    python3 scripts/contact_summary.py results/contact MEMBERS

Reads the reports scripts/make_results.sh contact writes (one per terrain
cell and pose, each scoring every law on the same members) and writes
DIR/summary.md (the tables) and DIR/breaks.png (the median tail error of
each law against the tyre friction, truth and odometry pose).
"""

import json
import os
import subprocess
import sys

CELLS = [
    ("nominal", "nominal contact (tyre friction 1)"),
    ("mu0.5", "tyre friction 0.5"),
    ("mu0.3", "tyre friction 0.3"),
    ("mu0.1", "tyre friction 0.1"),
    ("ice", "ice patch (friction 0.05) on the path"),
    ("slope", "5 degree slope"),
    ("bumps", "3 mm cables every 0.5 m"),
]
FRICTION = [("nominal", 1.0), ("mu0.5", 0.5), ("mu0.3", 0.3), ("mu0.1", 0.1)]


def sets_of(report):
    """(law, set report) for the main set and each baseline, in order."""
    out = [(report["gains"]["controller_type"], report["gains"])]
    out += [(b["controller_type"], b) for b in report["baselines"]]
    return out


def load(directory, name):
    path = os.path.join(directory, name + ".json")
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def mm(value):
    return "%.3g" % (1000.0 * value)


def cell_row(label, s):
    m = s["metrics"]
    return "| %s | %s | %s | %d / %d | %.3g | %s |" % (
        label, mm(m["tail_rms"]["median"]), mm(m["tail_rms"]["p90"]), s["failures"], s["members"],
        m["traction_peak"]["median"], mm(m["odometry_drift"]["worst"]))


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: contact_summary.py DIR MEMBERS")
    directory, members = sys.argv[1], int(sys.argv[2])
    lines = ["# Contact physics: every law on the MuJoCo engine", "",
             "Written by `scripts/make_results.sh contact` (`CONTACT_MEMBERS=%d`: %d members per cell, seed "
             "1001, the conditions of `results/controllers/infinity.gains.json`, 30 s runs, no long-horizon "
             "check). Tail error: RMS over the last third of the run, of the true tracked point [mm]; "
             "failures: diverged or `tail_max` > 1 cm (or the field profile's other criteria); traction: "
             "the largest |tau_i| / (r mu_i N_i) of a run, its median over the members (above 1 the tyre "
             "slips); drift: the largest distance between the odometry's pose and the true one, the worst "
             "member [mm]." % (members, members), ""]
    laws = None
    for pose in ("truth", "odometry"):
        lines += ["## Pose from the %s" % pose, ""]
        for cell, title in CELLS:
            report = load(directory, "%s-%s" % (cell, pose))
            lines += ["### %s" % title, "",
                      "| law | tail RMS median [mm] | p90 [mm] | failures | traction median | drift worst [mm] |",
                      "|---|---|---|---|---|---|"]
            for law, s in sets_of(report):
                lines.append(cell_row(law, s))
            lines.append("")
            laws = laws or [law for law, _ in sets_of(report)]

    lines += ["## Sim-to-sim: the same members on both engines", "",
              "The median tail RMS [mm] and the failures of each law at the nominal contact.", "",
              "| law | reduced, truth | MuJoCo, truth | ratio | reduced, odometry | MuJoCo, odometry | ratio |",
              "|---|---|---|---|---|---|---|"]
    rt, mt = load(directory, "reduced-truth"), load(directory, "nominal-truth")
    ro, mo = load(directory, "reduced-odometry"), load(directory, "nominal-odometry")
    for (law, a), (_, b), (_, c), (_, d) in zip(sets_of(rt), sets_of(mt), sets_of(ro), sets_of(mo)):
        def med(s):
            return s["metrics"]["tail_rms"]["median"]
        def cellof(s):
            return "%s (%d fail)" % (mm(med(s)), s["failures"])
        lines.append("| %s | %s | %s | %.2f | %s | %s | %.2f |" % (
            law, cellof(a), cellof(b), med(b) / med(a), cellof(c), cellof(d), med(d) / med(c)))
    lines.append("")

    lines += ["## Tuning for odometry (`scenarios/tune/odometry.yaml`)", "",
              "The set tuned with the traction limit (`traction_peak_max: 0.8`) beside the field set, on the "
              "same members; the truth pose with the field profile's localisation noise.", "",
              "| engine, pose | set | tail RMS median [mm] | p90 [mm] | failures | traction median | "
              "peak torque median [N m] | drift worst [mm] |", "|---|---|---|---|---|---|---|---|"]
    for engine in ("reduced", "mujoco"):
        for pose in ("truth", "odometry"):
            report = load(directory, "tuned-%s-%s" % (engine, pose))
            for label, s in (("tuned for odometry", report["gains"]), ("field set", report["baselines"][0])):
                m = s["metrics"]
                lines.append("| %s, %s | %s | %s | %s | %d / %d | %.3g | %.3g | %s |" % (
                    engine, pose, label, mm(m["tail_rms"]["median"]), mm(m["tail_rms"]["p90"]), s["failures"],
                    s["members"], m["traction_peak"]["median"], m["torque_peak"]["median"],
                    mm(m["odometry_drift"]["worst"])))
    lines.append("")
    with open(os.path.join(directory, "summary.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines))

    # The figure: median tail RMS against the tyre friction, one line a law.
    data = os.path.join(directory, "breaks.dat")
    with open(data, "w", encoding="utf-8") as f:
        for pose in ("truth", "odometry"):
            for i, law in enumerate(laws):
                f.write("# %s %s\n" % (pose, law))
                for cell, mu in FRICTION:
                    s = sets_of(load(directory, "%s-%s" % (cell, pose)))[i][1]
                    f.write("%g %.9g %.9g\n" % (mu, s["metrics"]["tail_rms"]["median"],
                                                  s["failures"] / s["members"]))
                f.write("\n\n")
    n = len(laws)
    plots = []
    for column, ylabel, scale in ((3, "failing members [%]", "unset logscale y\nset yrange [0:105]"),
                                  (2, "median tail RMS [mm]", "set logscale y\nset autoscale y")):
        for p, pose in enumerate(("truth", "odometry")):
            factor = 100 if column == 3 else 1000
            series = ", ".join("'%s' index %d u 1:($%d*%d) w lp lw 2 pt %d t '%s'" % (
                data, p * n + i, column, factor, 5 + i, law) for i, law in enumerate(laws))
            plots.append("\n".join(["set title 'pose from the %s'" % pose, scale, "set ylabel '%s'" % ylabel,
                                     "plot " + series]))
    script = "\n".join([
        "set terminal pngcairo size 1300,900 noenhanced",
        "set output '%s'" % os.path.join(directory, "breaks.png"),
        "set multiplot layout 2,2 title 'paper-infinity on MuJoCo, every law against the tyre friction "
        "(%d members; the ASMC variants are the SMC set)'" % members,
        "set logscale x", "set xrange [0.08:1.2]", "set xlabel 'tyre friction mu'", "set key top right", "set grid"]
        + plots + ["unset multiplot"])
    subprocess.run(["gnuplot"], input=script, text=True, check=True)
    os.remove(data)


if __name__ == "__main__":
    main()
