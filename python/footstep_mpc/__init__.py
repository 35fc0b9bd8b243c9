"""FootstepMPC from Python.

The toolkit's optimization core and experiments (C++20) behind NumPy arrays:

* ``solve_qp(P, q, G, h, A, b, lb, ub, solver)``: a convex QP (qpsolvers' conventions);
* ``solve_file(path, solver, time_limit)``: a QPS/MPS or CBF file, integers through the
  branch-and-bound;
* ``plan(config)``, ``simulate(config)``: one footstep MPC solve (``fmpc plan``) and one
  closed-loop run (``fmpc sim``) from a YAML path or a dict of the same schema;
* ``sweep(spec, out, jobs, shard, resume)``: a parametric sweep (``fmpc sweep``).

Bad input raises ``ValueError`` (``ConfigError`` for configs, whose message is the toolkit's
``FILE:LINE: KEY: expected ..., got ...``); the outcome of a solve is a status string.
"""

import json as _json
import os as _os
import shutil as _shutil
import tempfile as _tempfile

import numpy as _np

from ._core import ConfigError, Solution, solve_file, solve_qp  # noqa: F401
from . import _core

__all__ = [
    "ConfigError",
    "Solution",
    "PlanResult",
    "SimulationResult",
    "solve_qp",
    "solve_file",
    "plan",
    "simulate",
    "sweep",
]

__version__ = "0.1.0"

_DICT_CONFIG_NAME = "<config dict>"


def _table(columns):
    """(name, values) pairs -> a pandas DataFrame when pandas imports, else a dict of arrays.

    Text columns become object arrays with None for empty cells (as pandas.read_csv reads the
    same file, up to NaN for None)."""
    data = {}
    for name, values in columns:
        if isinstance(values, _np.ndarray):
            data[name] = values
        else:
            data[name] = _np.array([v if v != "" else None for v in values], dtype=object)
    try:
        import pandas as pd
    except ImportError:
        return data
    return pd.DataFrame(data)


class _ConfigFile:
    """A config given as a path or as a dict.

    A dict is written as YAML (JSON text, which YAML reads) into a hidden file in ``base_dir``
    (default: the current folder) so that its relative paths resolve from there exactly as
    they would from a config file in that folder; error messages name it ``<config dict>``.
    """

    def __init__(self, config, base_dir=None):
        self._temp = None
        if isinstance(config, (str, _os.PathLike)):
            self.path = _os.fspath(config)
            return
        if not isinstance(config, dict):
            raise TypeError("config: expected a path or a dict, got " + type(config).__name__)
        folder = _os.fspath(base_dir) if base_dir is not None else _os.getcwd()
        fd, self._temp = _tempfile.mkstemp(prefix=".footstep_mpc_", suffix=".yaml", dir=folder)
        with _os.fdopen(fd, "w") as f:
            # One key per line, so that a message's line number points at the key.
            f.write(_json.dumps(config, indent=1))
            f.write("\n")
        self.path = self._temp

    def rename_in(self, message):
        return message.replace(self._temp, _DICT_CONFIG_NAME) if self._temp else message

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._temp and _os.path.exists(self._temp):
            _os.remove(self._temp)
        return False


class _OutDir:
    """The output folder of a command: the caller's, or a temporary one removed afterwards."""

    def __init__(self, out):
        self._temp = out is None
        self.path = _tempfile.mkdtemp(prefix="footstep_mpc_") if out is None else _os.fspath(out)
        if not self._temp:
            _os.makedirs(self.path, exist_ok=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._temp:
            _shutil.rmtree(self.path, ignore_errors=True)
        return False


def _run(fn, config, out, base_dir):
    with _ConfigFile(config, base_dir) as cfg, _OutDir(out) as o:
        try:
            return fn(cfg.path, o.path)
        except ConfigError as e:
            raise ConfigError(cfg.rename_in(str(e))) from None


class PlanResult:
    """Result of plan(): ``plan`` (the plan.json document as a dict) and ``timeseries`` (the
    DCM, DCM velocity, VRP, references and CoM on the MPC's time grid: a DataFrame, or a dict
    of NumPy arrays without pandas). ``status`` is the branch-and-bound's status."""

    def __init__(self, document, columns, log):
        self.plan = document
        self.timeseries = _table(columns)
        self.log = log

    def __iter__(self):
        """``plan, timeseries = footstep_mpc.plan(config)``."""
        return iter((self.plan, self.timeseries))

    @property
    def status(self):
        return self.plan["solver"]["status"]

    def __repr__(self):
        return "<footstep_mpc.PlanResult status=%s steps=%d>" % (
            self.status,
            len(self.plan.get("adjustments", [])),
        )


class SimulationResult:
    """Result of simulate(): ``summary`` (summary.json as a dict), ``timeseries``
    (timeseries.csv: a DataFrame, or a dict of NumPy arrays without pandas) and ``timings``
    (timings.json: measured times, never part of a result)."""

    def __init__(self, document, columns, timings, log):
        self.summary = document
        self.timeseries = _table(columns)
        self.timings = timings
        self.log = log

    def __iter__(self):
        """``summary, timeseries = footstep_mpc.simulate(config)``."""
        return iter((self.summary, self.timeseries))

    def __repr__(self):
        return "<footstep_mpc.SimulationResult controller=%s fell=%s>" % (
            self.summary.get("controller"),
            self.summary.get("fell"),
        )


def plan(config, out=None, base_dir=None):
    """One footstep MPC solve, as ``fmpc plan CONFIG --out OUT --no-plot``.

    config: path of a plan config (docs/mpc.md, e.g. data/mpc/plan_1.yaml) or a dict of the
    same schema (relative paths in a dict resolve from base_dir, default the current folder).
    out: folder that keeps plan.json (default: a temporary folder, removed).
    Returns a PlanResult (``plan`` dict, ``timeseries``). A bad config raises ConfigError
    with ``FILE:LINE: KEY: ...``. The GIL is released during the solve.
    """
    document, columns, _, log = _run(_core._plan, config, out, base_dir)
    return PlanResult(document, columns, log)


def simulate(config, out=None, base_dir=None):
    """One closed-loop run, as ``fmpc sim CONFIG --out OUT --no-plot``.

    config: path of a sim config (docs/closed_loop.md, data/sims/) or a dict of the same
    schema (relative paths resolve from base_dir, default the current folder). out: folder
    that keeps summary.json, timeseries.csv, timings.json (default: temporary, removed).
    Returns a SimulationResult (``summary`` dict, ``timeseries``, ``timings``). A bad config
    raises ConfigError with ``FILE:LINE: KEY: ...``. The GIL is released during the run.
    """
    document, columns, timings, log = _run(_core._simulate, config, out, base_dir)
    return SimulationResult(document, columns, timings, log)


def sweep(spec, out, jobs=1, shard=None, resume=False, base_dir=None):
    """A parametric sweep, as ``fmpc sweep SPEC --out OUT --jobs JOBS [--shard] [--resume]``.

    spec: path of a sweep spec (docs/sweeps.md, data/sweeps/) or a dict of the same schema
    (a dict's relative paths, e.g. base_file, resolve from base_dir, default the current
    folder). out: the output folder (kept: journal, manifest, results.csv). shard: None, "K/N"
    (or a (K, N) tuple), or "slurm" (K and N from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT).
    resume: continue an interrupted run in out. Returns the results table (results.csv: a
    pandas DataFrame, or a dict of NumPy arrays without pandas; empty while the shard is
    incomplete); a DataFrame carries ``attrs["manifest"]`` (manifest.json), ``attrs["timings"]``
    and ``attrs["log"]`` (what the command printed). A bad spec raises ConfigError with
    ``FILE:LINE: KEY: ...``. The GIL is released while the sweep runs.
    """
    if out is None:
        raise ValueError("out: expected a folder, got None")
    if isinstance(shard, tuple):
        shard = "%d/%d" % shard
    if not isinstance(jobs, int) or jobs < 1:
        raise ValueError("jobs: expected an integer >= 1, got %r" % (jobs,))
    out = _os.fspath(out)

    def run(path, o):
        return _core._sweep(path, o, jobs, shard, bool(resume))

    with _ConfigFile(spec, base_dir) as cfg:
        _os.makedirs(out, exist_ok=True)
        try:
            document, columns, timings, log = run(cfg.path, out)
        except ConfigError as e:
            raise ConfigError(cfg.rename_in(str(e))) from None
    table = _table(columns)
    if hasattr(table, "attrs"):
        table.attrs.update(manifest=document, timings=timings, log=log, out=out)
    return table
