"""asmc from Python: the simulator, the batched ensembles, tuning, validation,
stress, identification and export of asmc, driven from NumPy.

Every function runs asmc's own C++ code in this process (it never starts the
command line). Keyword arguments mirror the command line's flags
(``budget=600`` is ``--budget 600``, ``checkpoint_every=2`` is
``--checkpoint-every 2``) and ``set`` takes the dotted scenario keys of
``--set``. A scenario, a gain set or a config may be a built-in name, a path
or a dict. Bad input raises :class:`InputError` (a ``ValueError``) with the
command line's one-line message; a diverged run is a result, not an
exception; Ctrl-C stops a long call within a second with
``KeyboardInterrupt`` and leaves no file behind.

    >>> import asmc
    >>> run = asmc.simulate("paper-circle")
    >>> run.metrics["tail_rms_error_m"], run["x"][-1]

See docs/python.md for the whole interface.
"""

import json
import os
import tempfile

import numpy as np

from . import _core

__all__ = ["InputError", "Run", "Evaluation", "simulate", "evaluate", "tune", "validate", "stress",
           "identify", "export", "scenarios"]
__version__ = _core.version

InputError = _core.InputError
InputError.__doc__ = "Bad input: the message is the command line's one line (file, key, what is allowed)."

#: The columns of a run log, in order (the CSV of ``asmc simulate --out``).
LOG_COLUMNS = _core.log_columns.split(",")


class Run:
    """One closed-loop run.

    ``run["x"]``, ``run["tau1"]``, ... are NumPy arrays of the log's columns
    (``run.columns`` lists them); ``run.log`` is the whole log as an array of
    shape (steps, 18); ``run.metrics`` is the dict ``asmc simulate --metrics``
    writes under ``metrics``; ``run.diverged`` tells whether it diverged.
    """

    def __init__(self, log, document):
        self.log = log
        self.document = document
        self.columns = list(LOG_COLUMNS)
        self.metrics = document["metrics"]

    def __getitem__(self, column):
        try:
            return self.log[:, self.columns.index(column)]
        except ValueError:
            raise KeyError(f"{column!r} is not a column of the run log (one of {', '.join(self.columns)})") from None

    @property
    def diverged(self):
        return bool(self.metrics["diverged"])

    def csv(self):
        """The log as the text of ``asmc simulate --out`` writes, byte for byte."""
        return _core.log_csv(self.log)

    def to_frame(self):
        """The log as a pandas DataFrame (pandas imported on first use)."""
        import pandas as pd
        return pd.DataFrame(self.log, columns=self.columns)

    def __repr__(self):
        return (f"<asmc.Run {self.document['scenario']} ({self.document['controller']}): {len(self.log)} steps, "
                f"tail RMS {self.metrics['tail_rms_error_m']:.4g} m{', diverged' if self.diverged else ''}>")


class Evaluation:
    """Gain sets scored on the same ensemble members (common random numbers).

    ``objective`` (shape (N,)) is the tuner's objective of each set, penalties
    included (what a gain file records as ``objective.value``); ``cost`` the
    same before penalties; ``metrics[name]`` has shape (N, members) for every
    run metric (``tail_rms``, ``torque_peak``, ...), with ``member_cost`` and
    ``diverged``; ``members`` names the members; ``spec`` is the objective.
    """

    def __init__(self, objective, cost, metrics, members, spec):
        self.objective, self.cost, self.metrics, self.members, self.spec = objective, cost, metrics, members, spec

    def __repr__(self):
        return f"<asmc.Evaluation {len(self.objective)} gain sets on {len(self.members)} members: {self.spec}>"


def _path(value, tmp, name):
    """A built-in name or a path as is; a dict written to a file in `tmp`."""
    if value is None:
        return ""
    if isinstance(value, dict):
        path = os.path.join(tmp, name)
        with open(path, "w") as f:
            json.dump(value, f)  # JSON is YAML too: scenario and config files read it
        return path
    return os.fspath(value)


def _sets(value):
    if value is None:
        return []
    if isinstance(value, dict):
        return [f"{k}={json.dumps(v) if isinstance(v, (list, dict, bool)) else v}" for k, v in value.items()]
    if isinstance(value, str):
        return [value]
    return list(value)


def _flags(options):
    """Keyword arguments as flags: name=value is --name value, True a bare flag, a list repeats it."""
    args = []
    for name, value in options.items():
        if value is None or value is False:
            continue
        flag = "--" + name.replace("_", "-")
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            for item in value:
                args += [flag, os.fspath(item) if isinstance(item, os.PathLike) else str(item)]
        else:
            args += [flag, os.fspath(value) if isinstance(value, os.PathLike) else str(value)]
    return args


def _scenario_flags(tmp, scenario, gains, set, conditions, config=None):
    args = []
    if scenario is not None:
        args += ["--scenario", _path(scenario, tmp, "scenario.yaml")]
    if gains is not None:
        args += ["--gains", _path(gains, tmp, "gains_in.json")]
    for s in _sets(set):
        args += ["--set", s]
    if conditions is not None:
        args += ["--conditions", conditions]
    if config is not None:
        args += ["--config", _path(config, tmp, "config.yaml")]
    return args


def _run(args, progress):
    status = _core.run(args, progress)
    if status not in (0, 3):  # 3: the run finished, and diverged or failed a member
        raise RuntimeError(f"asmc {args[0]} ended with status {status}")
    return status


def _read(path):
    with open(path) as f:
        return json.load(f)


def simulate(scenario="paper-infinity", gains=None, set=None, conditions=None, progress=None):
    """One closed-loop run of a scenario, as ``asmc simulate``.

    scenario: a built-in name (``asmc.scenarios()``), a YAML path or a dict of
    scenario keys. gains: a gain file (path or dict) whose gains, and recorded
    conditions unless ``conditions="scenario"``, apply. set: ``{"key":
    value}`` or ``["key=value", ...]``, as ``--set``. progress: a callable
    ``(label, done, total)``. Returns a :class:`Run`.
    """
    with tempfile.TemporaryDirectory() as tmp:
        log, doc = _core.simulate(_path(scenario, tmp, "scenario.yaml"), _path(gains, tmp, "gains_in.json"),
                                  _sets(set), conditions or "", progress)
    return Run(log, json.loads(doc))


def evaluate(gain_sets, scenario=None, config=None, ensemble=None, seed=1, threads=0, variables=None,
             controller=None, set=None, progress=None):
    """The objective of each gain set on the same ensemble members: the hook
    for an optimiser of one's own.

    The members are those ``asmc tune`` draws with the same scenario, config,
    ``ensemble`` (default: the config's ``ensemble.size``, 16 without one) and
    ``seed``, so the objective of a tuned set equals the one its gain file
    records. gain_sets: a list of gain documents (dicts as ``tune`` writes, or
    paths), or an N x d array whose columns ``variables`` names (``lambda1``,
    ``k_init2``, ``width``, ...; a name without 1 or 2 sets both channels) of
    the law ``controller`` (default: the config's ``controller_type``).
    threads: 0 for all cores. Runs with the GIL released. Returns an
    :class:`Evaluation`.
    """
    keys = [("search.seed", str(seed)), ("threads", str(threads))]
    if ensemble is not None:
        keys.append(("ensemble.size", str(ensemble)))
    if controller is not None:
        keys.append(("controller_type", controller))
    docs, matrix = [], np.zeros((0, 0))
    if isinstance(gain_sets, np.ndarray) or (isinstance(gain_sets, (list, tuple)) and gain_sets
                                             and not isinstance(gain_sets[0], (dict, str, os.PathLike))):
        matrix = np.atleast_2d(np.asarray(gain_sets, dtype=float))
        if variables is None:
            raise InputError("gain_sets: an N x d array needs variables= naming its d columns")
    else:
        for g in gain_sets:
            docs.append(json.dumps(g if isinstance(g, dict) else _read(g)))
    with tempfile.TemporaryDirectory() as tmp:
        objective, cost, metrics, members, spec = _core.evaluate(
            _path(scenario, tmp, "scenario.yaml"), _sets(set), _path(config, tmp, "config.yaml"), keys, docs,
            list(variables or []), matrix, progress)
    return Evaluation(objective, cost, metrics, members, spec)


def tune(scenario=None, config=None, gains=None, set=None, progress=None, **options):
    """Tune a law's gains, as ``asmc tune``; returns the gain document.

    options are tune's flags: controller, budget, ensemble, seed, objective,
    algorithm, threads, nested, adversarial, pareto, max_time, checkpoint,
    resume, ... (``asmc tune --help``). progress: a callable ``(label, done,
    total)``, called as evaluations end.
    """
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "gains.json")
        _run(["tune", "--quiet", "--out", out] + _scenario_flags(tmp, scenario, gains, set, None, config) +
             _flags(options), progress)
        return _read(out)


def validate(gains, seed, scenario=None, set=None, conditions=None, progress=None, **options):
    """Score a gain set (path or dict) on fresh members, as ``asmc validate``;
    returns its report document. options: ensemble, baseline (a list),
    corners, objective, tail_tolerance, torque_limit, limit, long_horizon,
    threads, ... (``asmc validate --help``)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "validation.json")
        _run(["validate", "--quiet", "--out", out, "--seed", str(seed)] +
             _scenario_flags(tmp, scenario, gains, set, conditions) + _flags(options), progress)
        return _read(out)


def stress(gains, config=None, scenario=None, set=None, progress=None, **options):
    """Search for a gain set's worst case, as ``asmc stress``; returns its
    report document. options: target, budget, seed, sampled, algorithm, ...
    (``asmc stress --help``)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "stress.json")
        _run(["stress", "--quiet", "--out", out] + _scenario_flags(tmp, scenario, gains, set, None, config) +
             _flags(options), progress)
        return _read(out)


def _log_file(log, tmp, k):
    if isinstance(log, (str, os.PathLike)):
        return os.fspath(log)
    path = os.path.join(tmp, f"log{k}.csv")
    if hasattr(log, "to_csv"):  # a pandas DataFrame
        log.to_csv(path, index=False)
        return path
    if isinstance(log, dict):
        names = list(log)
        data = np.column_stack([np.asarray(log[n], dtype=float) for n in names])
        np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")
        return path
    raise InputError(f"logs[{k}]: must be a path, a dict of columns or a pandas DataFrame")


def identify(logs, config=None, scenario=None, set=None, progress=None, **options):
    """Identify friction and inertia from wheel logs, as ``asmc identify``;
    returns the params document. logs: paths, dicts of columns or pandas
    DataFrames (columns t, tau1, tau2, omega1, omega2, or a ``columns=``
    map). options: method, holdout, validate_on, fix, free, bound, prior,
    horizons, ... (``asmc identify --help``)."""
    if isinstance(logs, (str, os.PathLike, dict)) or hasattr(logs, "to_csv"):
        logs = [logs]
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "params.json")
        files = [_log_file(log, tmp, k) for k, log in enumerate(logs)]
        args = ["identify"] + files + ["--quiet", "--out", out] + _scenario_flags(tmp, scenario, None, set, None, config)
        _run(args + _flags(options), progress)
        return _read(out)


def export(gains, out, scenario=None, set=None, conditions=None, **options):
    """Write a gain set's controller as dependency-free C99 into the folder
    `out`, as ``asmc export``: asmc_controller.h with its replay proof
    (asmc_replay.c, asmc_replay.csv). Returns the paths written."""
    with tempfile.TemporaryDirectory() as tmp:
        _run(["export", "--quiet", "--out", os.fspath(out)] + _scenario_flags(tmp, scenario, gains, set, conditions) +
             _flags(options), None)
    return sorted(os.path.join(os.fspath(out), f) for f in ("asmc_controller.h", "asmc_replay.c", "asmc_replay.csv"))


def scenarios():
    """The names of the built-in scenarios."""
    return _core.builtin_scenarios()
