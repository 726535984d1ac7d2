"""asmc from Python: the simulator, the batched ensembles, tuning, validation,
stress, identification and export of asmc, driven from NumPy.

Every function runs asmc's jobs (the C++ library asmc::app) in this process:
it never starts the command line, builds no argument list and writes no
temporary file. Keyword arguments are the jobs' options, the command line's
flags (``budget=600`` is ``--budget 600``, ``checkpoint_every=2`` is
``--checkpoint-every 2``; ``asmc.TuneOptions.keywords()`` lists them), checked
by the same rows; ``set`` takes the dotted scenario keys of ``--set``. A
scenario, a gain set or a config may be a built-in name, a path or a dict
(passed in memory). Bad input raises :class:`InputError` (a ``ValueError``)
with the command line's one-line message; a diverged run is a result, not an
exception; Ctrl-C stops a long call within a second with
``KeyboardInterrupt`` and leaves no file behind.

    >>> import asmc
    >>> run = asmc.simulate("paper-circle")
    >>> run.metrics["tail_rms"], run["x"][-1]

See docs/python.md for the whole interface.
"""

import json
import os

import numpy as np

from . import _core

__all__ = ["InputError", "Run", "Evaluation", "simulate", "evaluate", "tune", "validate", "stress",
           "identify", "export", "excite", "reproduce", "adaptation_map", "hil", "pil", "plant_server", "scenarios",
           "SimulateOptions", "TuneOptions", "ValidateOptions", "StressOptions", "IdentifyOptions", "ExportOptions",
           "ExciteOptions", "ReproduceOptions", "AdaptationMapOptions", "HilOptions", "PilOptions", "PlantServerOptions"]
__version__ = _core.version

InputError = _core.InputError
SimulateOptions, TuneOptions, ValidateOptions = _core.SimulateOptions, _core.TuneOptions, _core.ValidateOptions
StressOptions, IdentifyOptions, ExportOptions = _core.StressOptions, _core.IdentifyOptions, _core.ExportOptions
ExciteOptions, ReproduceOptions, AdaptationMapOptions = (_core.ExciteOptions, _core.ReproduceOptions,
                                                         _core.AdaptationMapOptions)
HilOptions, PlantServerOptions = _core.HilOptions, _core.PlantServerOptions
PilOptions = _core.PilOptions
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
                f"tail RMS {self.metrics['tail_rms']:.4g} m{', diverged' if self.diverged else ''}>")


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


#: The options that name files the command line writes; a Python call returns its documents instead.
_OUTPUTS = ("out", "markdown", "plot", "report", "trace", "metrics", "record_log", "scenario_out")


class _Call:
    """One job call: its options object and the dicts it passes in memory."""

    def __init__(self, options_class, job):
        self.options = options_class()
        self.documents = {}
        self.job = job

    def document(self, value, name):
        """A built-in name or a path as is; a dict as an in-memory document named '<NAME dict>'."""
        if isinstance(value, dict):
            key = f"<{name} dict>"
            self.documents[key] = json.dumps(value)  # JSON is YAML too: every reader takes it
            return key
        return os.fspath(value)

    def set(self, **options):
        for name, value in options.items():
            if name in _OUTPUTS:
                raise InputError(f"{name}: the command line's output file; asmc.{self.job} returns its documents "
                                 "(write them with json.dump)")
            if value is None:
                continue
            if name in ("scenario", "gains", "config") and (isinstance(value, (dict, str)) or
                                                            isinstance(value, os.PathLike)):
                value = self.document(value, name)
            elif name == "set":
                value = _sets(value)
            self.options.update(**{name: value})
        return self


def _sets(value):
    if isinstance(value, dict):
        return [f"{k}={json.dumps(v) if isinstance(v, (list, dict, bool)) else v}" for k, v in value.items()]
    if isinstance(value, str):
        return [value]
    return list(value)


def _run(job, options_class, progress, **options):
    call = _Call(options_class, job).set(**options)
    return getattr(_core, job)(call.options, call.documents, progress)


def simulate(scenario="paper-infinity", gains=None, set=None, conditions=None, progress=None):
    """One closed-loop run of a scenario, as ``asmc simulate``.

    scenario: a built-in name (``asmc.scenarios()``), a YAML path or a dict of
    scenario keys. gains: a gain file (path or dict) whose gains, and recorded
    conditions unless ``conditions="scenario"``, apply. set: ``{"key":
    value}`` or ``["key=value", ...]``, as ``--set``. progress: a callable
    ``(label, done, total)``. Returns a :class:`Run`.
    """
    summary = _run("simulate", SimulateOptions, progress, scenario=scenario, gains=gains, set=set,
                   conditions=conditions)
    return Run(summary.log, summary.document())


def evaluate(gain_sets, scenario=None, config=None, ensemble=None, seed=1, threads=0, variables=None,
             controller=None, set=None, progress=None):
    """The objective of each gain set on the same ensemble members: the hook
    for an optimiser of one's own.

    The members are those ``asmc tune`` draws with the same scenario, config,
    ``ensemble`` (default: the config's ``ensemble.size``, 16 without one) and
    ``seed``, so the objective of a tuned set equals the one its gain file
    records. gain_sets: a list of gain documents (dicts as ``tune`` writes, or
    paths), or an (N, d) array whose columns ``variables`` names (``lambda1``,
    ``k_init2``, ``width``, ...; a name without 1 or 2 sets both channels) of
    the law ``controller`` (default: the config's ``controller_type``).
    threads: 0 for all cores. Runs with the GIL released. Returns an
    :class:`Evaluation`.
    """
    call = _Call(TuneOptions, "evaluate").set(scenario=scenario, config=config, set=set, seed=seed,
                                              threads=threads, ensemble=ensemble, controller=controller)
    docs, matrix = [], None
    if isinstance(gain_sets, np.ndarray) or (isinstance(gain_sets, (list, tuple)) and gain_sets
                                             and not isinstance(gain_sets[0], (dict, str, os.PathLike))):
        matrix = np.asarray(gain_sets, dtype=float)
        if matrix.ndim == 1:
            matrix = matrix[np.newaxis, :]
        if variables is None:
            raise InputError("gain_sets: an (N, d) array needs variables= naming its d columns")
    else:
        for g in gain_sets:
            docs.append(json.dumps(g if isinstance(g, dict) else _read(g)))
    objective, cost, metrics, members, spec = _core.evaluate(call.options, call.documents, docs,
                                                             list(variables or []), matrix, progress)
    return Evaluation(objective, cost, metrics, members, spec)


def _read(path):
    with open(path) as f:
        return json.load(f)


def tune(scenario=None, config=None, gains=None, set=None, progress=None, **options):
    """Tune a law's gains, as ``asmc tune``; returns the gain document.

    options are tune's options: controller, budget, ensemble, seed, objective,
    algorithm, threads, nested, no_nested, adversarial, pareto, max_time,
    checkpoint, resume, ... (``asmc.TuneOptions.keywords()``). progress: a
    callable ``(label, done, total)``, called as evaluations end.
    """
    return _run("tune", TuneOptions, progress, scenario=scenario, config=config, gains=gains, set=set,
                **options).document()


def validate(gains, seed, scenario=None, set=None, conditions=None, progress=None, **options):
    """Score a gain set (path or dict) on fresh members, as ``asmc validate``;
    returns its report document. options: ensemble, baseline (a list),
    corners, objective, tail_tolerance, torque_limit, limit, long_horizon,
    threads, ... (``asmc.ValidateOptions.keywords()``)."""
    call = _Call(ValidateOptions, "validate")
    call.set(scenario=scenario, set=set, conditions=conditions, seed=seed, **options)
    call.options.gains = call.document(gains, "gains")
    return _core.validate(call.options, call.documents, progress).document()


def stress(gains, config=None, scenario=None, set=None, progress=None, **options):
    """Search for a gain set's worst case, as ``asmc stress``; returns its
    report document. options: target, budget, seed, sampled, algorithm, ...
    (``asmc.StressOptions.keywords()``)."""
    call = _Call(StressOptions, "stress")
    call.set(config=config, scenario=scenario, set=set, **options)
    call.options.gains = call.document(gains, "gains")
    return _core.stress(call.options, call.documents, progress).document()


def _table(log, k):
    """A log as (name, columns, rows): a path stays a file; a DataFrame or a dict of columns is a table."""
    if hasattr(log, "to_numpy") and hasattr(log, "columns"):  # a pandas DataFrame
        return f"logs[{k}] (DataFrame)", [str(c) for c in log.columns], log.to_numpy(dtype=float)
    if isinstance(log, dict):
        names = list(log)
        return f"logs[{k}] (dict)", names, np.column_stack([np.asarray(log[n], dtype=float) for n in names])
    raise InputError(f"logs[{k}]: must be a path, a dict of columns or a pandas DataFrame")


def identify(logs, config=None, scenario=None, set=None, progress=None, **options):
    """Identify friction and inertia from wheel logs, as ``asmc identify``;
    returns the params document. logs: paths, dicts of columns or pandas
    DataFrames (columns t, tau1, tau2, omega1, omega2, or a ``columns=``
    map), in memory. options: method, holdout, validate_on, fix, free,
    bound, prior, horizons, ... (``asmc.IdentifyOptions.keywords()``)."""
    if isinstance(logs, (str, os.PathLike, dict)) or hasattr(logs, "to_numpy"):
        logs = [logs]
    call = _Call(IdentifyOptions, "identify").set(config=config, scenario=scenario, set=set, **options)
    files, tables = [], []
    for k, log in enumerate(logs):
        if isinstance(log, (str, os.PathLike)):
            files.append(os.fspath(log))
        else:
            tables.append(_table(log, k))
    call.options.logs = files
    return _core.identify(call.options, tables, call.documents, progress).document()


def export(gains, out, scenario=None, set=None, conditions=None, **options):
    """Write a gain set's controller as dependency-free C99 into the folder
    `out`, as ``asmc export``: asmc_controller.h with its replay proof
    (asmc_replay.c, asmc_replay.csv, and asmc_replay_counts.csv for a set tuned with encoders). Returns the
    paths written."""
    summary = _run("export", ExportOptions, None, gains=gains, scenario=scenario, set=set, conditions=conditions,
                   **options)
    return sorted(summary.write(os.fspath(out)))


def excite(scenario=None, config=None, set=None, progress=None, **options):
    """An open-loop torque input that makes a plant's parameters identifiable,
    as ``asmc excite``; returns (the CSV text t,tau1,tau2, the scenario that
    records a log with it as a dict)."""
    summary = _run("excite", ExciteOptions, progress, scenario=scenario, config=config, set=set, **options)
    return summary.csv(), summary.scenario()


def reproduce(progress=None, **options):
    """The paper's experiment on both scenarios, sign and sat switching, as
    ``asmc reproduce`` without its figures; returns (the metrics documents,
    the summary table as markdown)."""
    summary = _run("reproduce", ReproduceOptions, progress, **options)
    return summary.document(), summary.markdown()


def adaptation_map(gains, seed, scenario=None, set=None, progress=None, **options):
    """Where adaptation pays, as ``asmc adaptation-map``; returns the map document."""
    call = _Call(AdaptationMapOptions, "adaptation_map").set(scenario=scenario, set=set, seed=seed, **options)
    call.options.gains = call.document(gains, "gains")
    return _core.adaptation_map(call.options, call.documents, progress).document()


def plant_server(gains, progress=None, **options):
    """A gain file's plant in real time over UDP on loopback, for a controller
    process of one's own, as ``asmc plant-server``; returns the report
    document once the session ends. options: port (0: any free port), rate,
    duration, wait."""
    return _run("plant_server", PlantServerOptions, progress, gains=gains, **options).document()


def hil(gains, progress=None, **options):
    """The exported controller against the real-time plant over UDP on
    loopback, as ``asmc hil``; returns the report document."""
    return _run("hil", HilOptions, progress, gains=gains, **options).document()


def pil(gains, progress=None, **options):
    """The exported controller built for a Cortex-M4F and run on QEMU's
    MPS2-AN386 board against the simulator's replay, as ``asmc pil``;
    returns the report document (its error, code size and instructions a
    step). options: real ("float" or "double"), replay_duration, tolerance,
    timeout."""
    return _run("pil", PilOptions, progress, gains=gains, **options).document()


def scenarios():
    """The names of the built-in scenarios."""
    return _core.builtin_scenarios()
