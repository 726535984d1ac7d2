"""The Python package against the command line: the same numbers, the same
refusals, and interrupts, threads and progress as documented (docs/python.md).

Run by ctest (python.pytest), with PYTHONPATH at the build's python/ folder,
ASMC_BINARY the asmc binary and ASMC_SOURCE the source tree."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import asmc

ASMC = os.environ["ASMC_BINARY"]
SOURCE = os.environ["ASMC_SOURCE"]
HUSKY = os.path.join(SOURCE, "data", "borealtc-husky", "FLOORING")

# A small tuning problem: 4 members, 3 s runs, 8 evaluations.
SMALL = "search: {budget: 8}\nensemble: {size: 4}\nscenario:\n  simulation: {duration: 3}\n"


def cli(*args):
    r = subprocess.run([ASMC, *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


@pytest.fixture
def small(tmp_path):
    path = tmp_path / "small.yaml"
    path.write_text(SMALL)
    return str(path)


def test_simulate_gives_the_cli_log_byte_for_byte_and_its_metrics(tmp_path):
    out, metrics = tmp_path / "run.csv", tmp_path / "m.json"
    cli("simulate", "--scenario", "paper-circle", "--set", "simulation.duration=5", "--out", str(out),
        "--metrics", str(metrics), "-q")
    run = asmc.simulate("paper-circle", set={"simulation.duration": 5})
    assert run.csv() == out.read_text()
    assert run.metrics == json.loads(metrics.read_text())["metrics"]
    assert run.columns == out.read_text().splitlines()[0].split(",")
    assert run["x"].shape == (5000,) and run.log.shape == (5000, 18)
    # The arrays hold the doubles the CSV writes to 9 significant digits.
    csv = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.array_equal([float("%.9g" % v) for v in run["tau1"]], csv[:, 8])


def test_a_scenario_and_a_gain_set_may_be_dicts(tmp_path, small):
    gains = asmc.tune(config=small, seed=2)
    by_dict = asmc.simulate(gains=gains)
    path = tmp_path / "g.json"
    path.write_text(json.dumps(gains))
    by_path = asmc.simulate(gains=str(path))
    assert by_dict.csv() == by_path.csv()
    scenario = asmc.simulate({"trajectory": {"type": "circle"}, "simulation": {"duration": 2}})
    assert len(scenario["t"]) == 2000


def test_evaluate_of_a_tuned_set_gives_the_objective_its_gain_file_records(tmp_path, small):
    g = tmp_path / "g.json"
    cli("tune", "--config", small, "--seed", "3", "--out", str(g), "-q")
    doc = json.loads(g.read_text())
    ev = asmc.evaluate([doc], config=small, seed=3)
    assert ev.objective[0] == doc["objective"]["value"]
    assert len(ev.members) == 4 and ev.metrics["tail_rms"].shape == (1, 4)
    # The same set as a row of named variables, and many rows at once.
    names = [v["name"] for v in doc["variables"]]
    row = [v["value"] for v in doc["variables"]]
    rows = asmc.evaluate(np.array([row, row]), config=small, seed=3, variables=names)
    assert list(rows.objective) == [doc["objective"]["value"]] * 2
    # Another set scores otherwise on the same members.
    other = asmc.evaluate(np.array([[v * 1.5 for v in row]]), config=small, seed=3, variables=names)
    assert other.objective[0] != doc["objective"]["value"]


def test_evaluate_is_the_same_on_one_thread_and_on_all(small):
    sets = [asmc.tune(config=small, seed=4), asmc.tune(config=small, seed=5)]
    one = asmc.evaluate(sets, config=small, seed=7, threads=1)
    many = asmc.evaluate(sets, config=small, seed=7, threads=0)
    assert np.array_equal(one.objective, many.objective)
    assert np.array_equal(one.metrics["member_cost"], many.metrics["member_cost"])


def test_tune_validate_stress_return_the_cli_documents(tmp_path, small):
    g = tmp_path / "g.json"
    cli("tune", "--config", small, "--seed", "3", "--out", str(g), "-q")
    doc = asmc.tune(config=small, seed=3)
    cli_doc = json.loads(g.read_text())
    for key in ("objective", "variables", "conditions", "controller_type"):
        assert doc[key] == cli_doc[key], key
    v = tmp_path / "v.json"
    cli("validate", "--gains", str(g), "--seed", "9", "--ensemble", "6", "--out", str(v), "-q")
    val = asmc.validate(str(g), seed=9, ensemble=6)
    assert val["gains"]["objective"] == json.loads(v.read_text())["gains"]["objective"]
    out = tmp_path / "s.json"
    cli("stress", "--gains", str(g), "--budget", "6", "--sampled", "4", "--out", str(out), "-q")
    s = asmc.stress(str(g), budget=6, sampled=4)
    assert s["worst"] == json.loads(out.read_text())["worst"]
    assert s["search"]["evaluations"] == 6 and s["sampled"]["members"] == 4


def test_identify_gives_the_cli_estimates(tmp_path):
    log, cfg = os.path.join(HUSKY, "pro_00.csv"), os.path.join(SOURCE, "scenarios", "identify", "husky.yaml")
    out = tmp_path / "p.json"
    cli("identify", log, "--config", cfg, "--out", str(out), "-q")
    by_cli = json.loads(out.read_text())
    by_py = asmc.identify(log, config=cfg)
    assert by_py["parameters"] == by_cli["parameters"]


def test_identify_takes_a_dataframe(tmp_path):
    pd = pytest.importorskip("pandas")
    log = tmp_path / "log.csv"
    cli("simulate", "--record-log", str(log), "-q")
    frame = pd.read_csv(log)
    assert asmc.identify(frame)["parameters"] == asmc.identify(str(log))["parameters"]


def test_bad_input_raises_input_error_with_the_cli_line():
    with pytest.raises(asmc.InputError, match=r"--set: plant.m_c: must be a finite number >= 0.001"):
        asmc.simulate(set={"plant.m_c": 0})
    with pytest.raises(ValueError, match=r"--budget: must be a whole number in \[1, 100000000\] \(got '0'\)"):
        asmc.tune(budget=0)
    with pytest.raises(asmc.InputError, match="not a built-in scenario"):
        asmc.simulate("no-such-scenario")
    with pytest.raises(asmc.InputError, match="variables"):
        asmc.evaluate(np.ones((2, 3)))
    with pytest.raises(KeyError, match="not a column"):
        asmc.simulate()["speed"]


def test_a_diverged_run_is_a_result():
    run = asmc.simulate(set={"simulation.divergence_bound": 1e-4})
    assert run.diverged and "divergence_reason" in run.metrics
    assert len(run["t"]) < 30000


def test_progress_reaches_the_callback(small):
    seen = []
    asmc.tune(config=small, seed=2, no_nested=True, progress=lambda label, done, total: seen.append((label, done, total)))
    assert seen and seen[-1] == ("tune", 8, 8)
    assert all(a[1] <= b[1] for a, b in zip(seen, seen[1:]))


INTERRUPTED = r"""
import asmc, os, sys, time
start = time.time()
try:
    asmc.tune(config=sys.argv[1], budget=100000, ensemble=64, checkpoint=sys.argv[2], checkpoint_every=0)
except KeyboardInterrupt:
    print("interrupted", time.time() - start, flush=True)
"""


def test_ctrl_c_stops_a_long_call_within_a_second_and_leaves_no_file(tmp_path, small):
    ck = tmp_path / "ck.json"
    p = subprocess.Popen([sys.executable, "-c", INTERRUPTED, small, str(ck)], stdout=subprocess.PIPE, text=True,
                         env=os.environ, cwd=tmp_path)
    # The interrupt comes once the first evaluation is checkpointed (a state, not a time).
    deadline = time.time() + 300
    while not ck.exists() and p.poll() is None and time.time() < deadline:
        time.sleep(0.005)
    assert ck.exists(), "the call never checkpointed an evaluation"
    sent = time.time()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    assert "interrupted" in out, out
    assert time.time() - sent < 1.5
    # The tune's own files are in a folder of the call that is gone; only the checkpoint asked for stays.
    assert sorted(os.listdir(tmp_path)) == sorted(["small.yaml"] + (["ck.json"] if ck.exists() else []))


def test_export_writes_the_c_files(tmp_path, small):
    gains = asmc.tune(config=small, seed=2)
    files = asmc.export(gains, tmp_path / "c")
    assert [os.path.basename(f) for f in files] == ["asmc_controller.h", "asmc_replay.c", "asmc_replay.csv"]
    assert all(os.path.getsize(f) > 0 for f in files)


@pytest.mark.parametrize("example", ["scipy_tuning.py", "tail_error_figure.py", "identify_dataframe.py"])
def test_examples_run(tmp_path, example):
    env = dict(os.environ, ASMC_EXAMPLE_QUICK="1")
    r = subprocess.run([sys.executable, os.path.join(SOURCE, "examples", "python", example)], cwd=tmp_path,
                       capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.strip(), "an example says what it found"


def test_the_readme_python_lines_run():
    with open(os.path.join(SOURCE, "README.md")) as f:
        text = f.read()
    block = text.split("```python\n", 1)[1].split("```", 1)[0]
    scope = {}
    exec(compile(block, "README.md", "exec"), scope)
    assert scope["run"].metrics["tail_rms"] > 0
    assert scope["ev"].objective.shape == (1,) and scope["ev"].metrics["tail_rms"].shape == (1, 32)


def test_the_options_are_the_jobs_rows():
    o = asmc.TuneOptions()
    assert {"budget", "checkpoint_every", "seed", "threads", "scenario", "set"} <= set(o.keywords())
    o.budget = 12  # a Key row: the tuning config's search.budget
    assert o.budget == "12"
    o.checkpoint_every = 2.5
    assert o.checkpoint_every == 2.5
    with pytest.raises(asmc.InputError, match=r"--pareto-points: must be a whole number in \[2, 50\]"):
        o.pareto_points = 1
    with pytest.raises(asmc.InputError, match="no such option; did you mean 'budget'"):
        o.update(budgett=3)


def test_wrong_types_and_shapes_are_refused():
    with pytest.raises(asmc.InputError, match="--budget: must be INT, not a bool"):
        asmc.tune(budget=True)
    with pytest.raises(asmc.InputError, match="progress: must be a callable"):
        asmc.simulate(progress=5)
    with pytest.raises(asmc.InputError, match=r"must be \(N, d\)"):
        asmc.evaluate(np.zeros((2, 2, 2)), variables=["lambda", "gamma"])
    with pytest.raises(asmc.InputError, match="--seed: takes one value, not a list"):
        asmc.tune(seed=[1, 2])
    with pytest.raises(asmc.InputError, match="out: the command line's output file"):
        asmc.tune(out="g.json")


def test_dicts_travel_in_memory_and_no_temporary_file_is_written(tmp_path, monkeypatch):
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setenv("TMPDIR", str(scratch))
    config = {"search": {"budget": 4}, "ensemble": {"size": 2}, "scenario": {"simulation": {"duration": 2}}}
    gains = asmc.tune(config=config, seed=3, no_nested=True)
    run = asmc.simulate({"simulation": {"duration": 1}}, gains=gains, conditions="scenario")
    assert gains["conditions"]["tuned_with"].endswith("<config dict>")
    assert len(run["t"]) == 1000 and list(scratch.iterdir()) == [] and list(tmp_path.iterdir()) == [scratch]
    with pytest.raises(asmc.InputError, match=r"<scenario dict>: unknown key 'simulation.duratio'"):
        asmc.simulate({"simulation": {"duratio": 1}})
