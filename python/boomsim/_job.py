"""A job (or a study) as boomsim reads it: a path, a TOML string or a dict of sections, turned into
the text and source name that the C++ validator takes; its problems as (file, line, column, key,
message) tuples."""
import json
import math
import os
import re

from . import _boomsim

DICT_SOURCE = "<job dict>"
STRING_SOURCE = "<job string>"


class JobError(ValueError):
    """An invalid job: .problems are (file, line, column, key, message) tuples, str() the lines as
    `boomsim validate` prints them."""

    def __init__(self, lines, source):
        self.lines = list(lines)
        self.problems = [problem_tuple(line, source) for line in self.lines]
        super().__init__("\n".join(self.lines))


PROBLEM = re.compile(r"(\d+):(\d+): (.*?): (.*)\Z", re.S)


def problem_tuple(line, source):
    """'FILE:LINE:COL: KEY: message' as (file, line, column, key, message)."""
    rest = line[len(source) + 1:] if line.startswith(source + ":") else None
    match = PROBLEM.match(rest) if rest is not None else None
    if not match:
        return (source, 0, 0, "", line)
    return (source, int(match.group(1)), int(match.group(2)), match.group(3), match.group(4))


def _key(name):
    return name if re.fullmatch(r"[A-Za-z0-9_-]+", name) else json.dumps(name)


def _value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        return _value(value.tolist())
    raise TypeError(f"a job value must be a number, string, bool, list or dict, not {value!r}")


def _is_table_list(value):
    return isinstance(value, (list, tuple)) and value and all(isinstance(v, dict) for v in value)


def _table(lines, path, table):
    plain = {k: v for k, v in table.items() if not isinstance(v, dict) and not _is_table_list(v)}
    if path and (plain or not table):
        lines.append("[" + ".".join(_key(p) for p in path) + "]")
    for k, v in plain.items():
        lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in table.items():
        if isinstance(v, dict):
            _table(lines, path + [k], v)
        elif _is_table_list(v):
            for item in v:
                lines.append("[[" + ".".join(_key(p) for p in path + [k]) + "]]")
                for ik, iv in item.items():
                    lines.append(f"{_key(ik)} = {_value(iv)}")


def toml_text(sections):
    """A dict of sections ({"controller": {"c1": 20}, "name": "x"}) as TOML."""
    lines = []
    _table(lines, [], sections)
    return "\n".join(lines) + "\n"


def job_text(job):
    """(text, source) of a path, a TOML string, a dict of sections, or None (the paper job)."""
    if job is None:
        return _boomsim.default_job_text(), "(embedded paper job)"
    if isinstance(job, dict):
        return toml_text(job), DICT_SOURCE
    if isinstance(job, str) and ("\n" in job or "=" in job):
        return job, STRING_SOURCE
    if isinstance(job, (str, os.PathLike)):
        path = os.fspath(job)
        with open(path, "rb") as f:
            return f.read(), path
    raise TypeError(f"a job is a path, a TOML string or a dict of sections, not {type(job).__name__}")


def load(job, strict=False):
    """The validated job (boomsim._boomsim.Job); JobError with every problem otherwise, and with
    strict=True for its warnings too. A job load_job already gave is taken as it is."""
    if isinstance(job, _boomsim.Job):
        loaded, source = job, job.source
    else:
        text, source = job_text(job)
        loaded, problems = _boomsim.load_job(text, source)
        if loaded is None:
            raise JobError(problems, source)
    if strict and loaded.warnings:
        raise JobError([f"{f}:{l}:{c}: {k}: warning: {m}" for f, l, c, k, m in loaded.warnings],
                       source)
    return loaded
