"""boomsim.run and boomsim.read_run: a run as pandas DataFrames and dicts, made in-process by the
same pipeline as `boomsim run`, or read back from the folder a run wrote."""
import json
import os

import pandas

from . import _boomsim
from ._job import load


class RunError(RuntimeError):
    """A run that failed: .exit_code is what `boomsim run` would exit with (3: the solver failed,
    1: anything else)."""

    def __init__(self, message, exit_code):
        super().__init__(message)
        self.exit_code = exit_code


class SimulationError(RunError):
    """The solver failed (or the loop diverged): `boomsim run`'s exit 3."""


def _frame(table):
    frame = pandas.DataFrame(table["data"], columns=table["columns"])
    frame.attrs["units"] = dict(zip(table["columns"], table["units"]))
    return frame


def _steps(table):
    frame = _frame(table)
    frame["order"] = frame["order"].astype(int)
    return frame


class Run:
    """One run: .trajectory and .measured (None without [sensors]) with trajectory.csv's and
    measured.csv's SI columns, units in df.attrs["units"]; .steps (t, h, order); .metrics and
    .manifest as metrics.json and manifest.json hold them; .folder where its files are (None for
    a run kept in memory); .warnings (file, line, column, key, message); .left_envelope."""

    def __init__(self, trajectory, measured, steps, metrics, manifest, folder, left_envelope,
                 warnings=()):
        self.trajectory = trajectory
        self.measured = measured
        self.steps = steps
        self.metrics = metrics
        self.manifest = manifest
        self.folder = folder
        self.left_envelope = left_envelope
        self.warnings = list(warnings)

    def __repr__(self):
        where = self.folder if self.folder else "in memory"
        return (f"<boomsim.Run {self.manifest.get('job', {}).get('name', '?')}: "
                f"{len(self.trajectory)} samples, {where}>")


def run(job=None, *, outputs=("csv",), out=None, force=False, strict=False, controller=None):
    """Runs `job` (a path, a TOML string, a dict of sections; None: the paper's job) in this
    process, with the GIL released while it simulates. Without `out` nothing is written (outputs
    may then only be csv); with it the folder gets what `boomsim run --out OUT --only OUTPUTS`
    writes (an earlier run there is replaced; anything else only with force=True).

    controller: a callable f(t, measured, reference) -> Q that replaces the job's law, called
    once a tick of [controller] sample_period (the job must have one): measured is a numpy array
    of 12 (theta1, theta2, q11, q12, q21, q22, then their rates, as the sensors give them),
    reference one of 18 (r, r_dot, r_ddot, 6 each), Q 6 generalized forces (or 2, Q1 and Q2,
    with actuation = "joints", which applies only those). It may keep state between ticks. The
    job's actuators, sensors, delay and envelope apply as to a built-in law.

    A bad job raises JobError (strict=True: its warnings too), a failed run RunError
    (SimulationError when the solver failed or the controller raised, returned something other
    than Q, NaN or inf, or took longer than [controller] step_timeout; what it raised is the
    error's __cause__)."""
    loaded = load(job, strict)
    if isinstance(outputs, str):
        outputs = (outputs,)
    folder = os.fspath(out) if out is not None else None
    result = _boomsim.run(loaded, list(outputs), folder, force, controller)
    if "exit_code" in result:
        error = SimulationError if result["exit_code"] == 3 else RunError
        raise error(result["message"], result["exit_code"]) from result.get("raised")
    measured = result["measured"]
    return Run(_frame(result["trajectory"]), _frame(measured) if measured else None,
               _steps(result["steps"]), json.loads(result["metrics"]),
               json.loads(result["manifest"]), folder, result["left_envelope"], loaded.warnings)


def metadata_units(csv_path):
    """{column: unit} from the CSVW metadata boomsim writes beside a CSV file
    (NAME.csv-metadata.json: each column's `titles` and `schema:unitText`, "" where it has no
    unit); None where there is no such file."""
    try:
        with open(os.fspath(csv_path) + "-metadata.json") as f:
            columns = json.load(f)["tableSchema"]["columns"]
    except FileNotFoundError:
        return None
    return {c["titles"]: c.get("schema:unitText", "") for c in columns}


def _csv(path):
    # Every column of trajectory.csv and measured.csv is a number in SI units (a column of zeros
    # is read as integers otherwise). The units: the metadata's, or (a run written before
    # boomsim wrote it) the column table's.
    frame = pandas.read_csv(path, float_precision="round_trip").astype(float)
    units = metadata_units(path) or _boomsim.column_units()
    frame.attrs["units"] = {c: units.get(c, "") for c in frame.columns}
    return frame


def read_run(folder):
    """The Run a finished run's folder holds (trajectory.csv, measured.csv, steps.csv, metrics.json,
    manifest.json); a run written without csv has empty tables, one without [sensors] no
    measured (None)."""
    folder = os.fspath(folder)
    with open(os.path.join(folder, "manifest.json")) as f:
        manifest = json.load(f)
    with open(os.path.join(folder, "metrics.json")) as f:
        metrics = json.load(f)

    def table(name):
        path = os.path.join(folder, name)
        return _csv(path) if os.path.exists(path) else None

    trajectory = table("trajectory.csv")
    steps = table("steps.csv")
    if steps is not None:
        steps["order"] = steps["order"].astype(int)
        steps.attrs["units"] = {"t": "s", "h": "s", "order": ""}
    warnings = [(w.get("file"), w.get("line"), w.get("column"), w.get("key"), w.get("message"))
                for w in manifest.get("warnings", []) if isinstance(w, dict)]
    return Run(trajectory if trajectory is not None else pandas.DataFrame(),
               table("measured.csv"), steps if steps is not None else pandas.DataFrame(), metrics,
               manifest, folder, manifest.get("ended") == "envelope", warnings)
