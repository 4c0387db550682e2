"""boomsim.study and boomsim.read_study: a study run in-process as `boomsim study run` runs it,
and its summary as a DataFrame."""
import json
import os

import pandas

from . import _boomsim
from ._job import JobError, toml_text
from ._run import metadata_units

STUDY_SOURCE = "(study string)"


def read_study(folder):
    """summary.csv of a study folder (index, status, the varied keys, the metrics; FAILED and
    MISSING rows with empty metrics) with a `message` column: each failure's, from summary.json;
    df.attrs["units"] each column's unit, from summary.csv-metadata.json where it is there."""
    folder = os.fspath(folder)
    path = os.path.join(folder, "summary.csv")
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no summary yet (`boomsim study collect {folder}`)")
    frame = pandas.read_csv(path, float_precision="round_trip")
    messages = {}
    summary_json = os.path.join(folder, "summary.json")
    if os.path.exists(summary_json):
        with open(summary_json) as f:
            summary = json.load(f)
        for row in summary.get("rows", []):
            if isinstance(row, dict) and row.get("message"):
                messages[row.get("index")] = row["message"]
    frame["message"] = [messages.get(i, "") for i in frame["index"]]
    units = metadata_units(path)
    if units is not None:
        frame.attrs["units"] = {c: units.get(c, "") for c in frame.columns}
    return frame


def study(study, *, out, jobs=None):
    """Runs a study (a study file's path, its TOML text or a dict of sections; a text's base job
    is relative to the current folder) into the folder `out` on `jobs` threads (default: the CPUs
    this process may use), with the GIL released; returns read_study(out). A study folder that
    holds this study already runs only what it lacks. A bad study raises JobError."""
    if isinstance(study, dict):
        text, path = toml_text(study), os.path.join(os.getcwd(), STUDY_SOURCE)
    elif isinstance(study, str) and ("\n" in study or "=" in study):
        text, path = study, os.path.join(os.getcwd(), STUDY_SOURCE)
    else:
        path = os.fspath(study)
        with open(path, "rb") as f:
            text = f.read()
    if isinstance(text, bytes):
        text = text.decode("utf-8", errors="replace")
    jobs = _boomsim.available_cpus() if jobs is None else int(jobs)
    if jobs < 1:
        raise ValueError(f"jobs = {jobs}: accepted: at least 1")
    result = _boomsim.study(text, path, os.fspath(out), jobs)
    if "problems" in result:
        raise JobError(result["problems"], path)
    return read_study(out)
