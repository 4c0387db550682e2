"""boomsim from Python: the same C++ as the `boomsim` command, in this process (no subprocess).

    run(job, *, outputs=("csv",), out=None) -> Run       read_run(folder) -> Run
    study(study, *, out, jobs=None) -> DataFrame         read_study(folder) -> DataFrame
    linearize(job, t=0.0) -> Linearization (a Linear, with .plant)

A job is a path, a TOML string or a dict of sections ({"controller": {"c1": 20}}); None is the
paper's Section IV job. Bad jobs raise JobError (.problems: (file, line, column, key, message)).
"""
from ._boomsim import Job
from ._job import JobError, load as load_job, toml_text
from ._linear import Linear, Linearization, linearize
from ._run import Run, RunError, SimulationError, read_run, run
from ._study import read_study, study

__all__ = ["Job", "JobError", "Linear", "Linearization", "Run", "RunError", "SimulationError",
           "linearize", "load_job", "read_run", "read_study", "run", "study", "toml_text"]
