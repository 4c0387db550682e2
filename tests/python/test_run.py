"""boomsim.run and boomsim.read_run (python/boomsim/_run.py, python/run_binding.cc): the
trajectory equals the CSV `boomsim run` writes for the same job, bad jobs raise JobError with the
CLI's problems, outputs go where asked, long runs release the GIL."""
import json
import threading
import time

import pandas
import pytest

import boomsim
from conftest import ROOT


def read_csv(path):
    return pandas.read_csv(path, float_precision="round_trip")


def test_paper_run_equals_the_cli_csv(tmp_path, cli):
    done = cli("run", "--out", tmp_path / "cli", "--only", "csv")
    assert done.returncode == 0, done.stderr
    run = boomsim.run()
    assert run.folder is None
    for name, frame in (("trajectory.csv", run.trajectory), ("steps.csv", run.steps)):
        expected = read_csv(tmp_path / "cli" / name)
        assert list(frame.columns) == list(expected.columns)
        pandas.testing.assert_frame_equal(frame, expected, check_exact=True, check_dtype=False)
    assert run.measured is None
    with open(tmp_path / "cli" / "metrics.json") as f:
        assert run.metrics == json.load(f)
    assert run.manifest["job"]["name"] == "paper"
    assert run.manifest["ended"] == "end"
    assert "outputs" not in run.manifest  # nothing was written


def test_units_come_with_the_columns():
    units = boomsim.run().trajectory.attrs["units"]
    assert units["t"] == "s"
    assert units["theta1"] == "rad" and units["q11"] == "m"
    assert units["theta2_dot"] == "rad/s" and units["q22_dot"] == "m/s"
    assert units["Q1"] == "N m" and units["Q3"] == "N"
    assert units["x"] == "m" and units["energy"] == "J"


def test_a_dict_a_string_and_a_path_are_the_same_job(tmp_path):
    text = 'name = "soft"\n[controller]\nc1 = 10\nc2 = 10\n[simulation]\nduration = 2\n'
    (tmp_path / "soft.toml").write_text(text)
    as_dict = {"name": "soft", "controller": {"c1": 10, "c2": 10}, "simulation": {"duration": 2}}
    runs = [boomsim.run(j) for j in (text, tmp_path / "soft.toml", str(tmp_path / "soft.toml"),
                                     as_dict, boomsim.load_job(text))]
    for other in runs[1:]:
        pandas.testing.assert_frame_equal(runs[0].trajectory, other.trajectory, check_exact=True)
    assert runs[0].trajectory["t"].iloc[-1] == 2
    assert runs[1].manifest["job"]["source"] == str(tmp_path / "soft.toml")


def test_a_bad_job_raises_the_problems_the_cli_prints(tmp_path, cli):
    path = tmp_path / "bad.toml"
    path.write_text('[controller]\nc1 = -5\nc3 = 1\n[simulation]\nduration = "long"\n')
    printed = cli("validate", path)
    assert printed.returncode == 2
    lines = [l for l in printed.stderr.splitlines() if not l.startswith("boomsim:")]
    with pytest.raises(boomsim.JobError) as error:
        boomsim.run(path)
    assert error.value.lines == lines
    assert len(error.value.problems) == len(lines) == 3
    for (file, line, column, key, message), printed_line in zip(error.value.problems, lines):
        assert printed_line == f"{file}:{line}:{column}: {key}: {message}"
    by_key = {p[3]: p for p in error.value.problems}
    assert by_key["controller.c1"][:3] == (str(path), 2, 6)
    assert by_key["controller.c3"][:3] == (str(path), 3, 1)
    assert by_key["simulation.duration"][1] == 5


def test_a_dict_job_names_its_keys():
    with pytest.raises(boomsim.JobError) as error:
        boomsim.run({"controller": {"c1": -5}})
    (file, line, column, key, message), = error.value.problems
    assert (file, key) == ("<job dict>", "controller.c1")
    assert line == 2 and column > 0 and message


def test_outputs_into_a_folder_and_read_back(tmp_path):
    out = tmp_path / "run"
    run = boomsim.run(None, outputs=("csv", "figures", "report"), out=out)
    assert run.folder == str(out)
    assert (out / "report.html").exists() and (out / "trajectory.csv").exists()
    # The figures: drawn by the render module, found relative to the extension.
    assert (out / "fig1_theta2_tracking.png").exists()
    assert "trajectory.csv" in [o["name"] for o in run.manifest["outputs"]]
    back = boomsim.read_run(out)
    pandas.testing.assert_frame_equal(run.trajectory, back.trajectory, check_exact=True)
    pandas.testing.assert_frame_equal(run.steps, back.steps, check_exact=True, check_dtype=False)
    assert back.metrics == run.metrics and back.manifest == run.manifest
    assert back.trajectory.attrs["units"]["Q2"] == "N m"
    memory = boomsim.run()
    pandas.testing.assert_frame_equal(run.trajectory, memory.trajectory, check_exact=True)


def test_files_need_a_folder_and_names_are_checked():
    with pytest.raises(ValueError, match="out="):
        boomsim.run(None, outputs=("figures",))
    with pytest.raises(ValueError, match="accepted: csv, figures, video, report"):
        boomsim.run(None, outputs=("pdf",), out="/nonexistent")


def test_measured_with_sensors_equals_the_cli(tmp_path, cli):
    path = ROOT / "assets" / "jobs" / "noisy-sensors.toml"
    done = cli("run", path, "--out", tmp_path / "cli", "--only", "csv")
    assert done.returncode == 0, done.stderr
    run = boomsim.run(path)
    for frame, name in ((run.measured, "measured.csv"), (run.trajectory, "trajectory.csv")):
        pandas.testing.assert_frame_equal(frame, read_csv(tmp_path / "cli" / name),
                                          check_exact=True, check_dtype=False)
    assert run.measured.attrs["units"]["theta1_dot"] == "rad/s"


def test_a_failing_solver_raises_simulation_error():
    with pytest.raises(boomsim.SimulationError) as error:
        boomsim.run({"simulation": {"max_steps": 5}})
    assert error.value.exit_code == 3


def test_a_long_run_releases_the_gil():
    job = {"simulation": {"duration": 400}}
    seconds = {}

    def work():
        start = time.perf_counter()
        boomsim.run(job)
        seconds["run"] = time.perf_counter() - start

    thread = threading.Thread(target=work)
    ticks = 0
    thread.start()
    while thread.is_alive():
        ticks += 1
        time.sleep(0.001)
    thread.join()
    # A tick is a 1 ms sleep; with the GIL held the main thread would wait out the whole
    # simulation (a tick or two), with it released it ticks all along (up to 1000 a second).
    assert seconds["run"] > 0.05
    assert ticks > 50 * seconds["run"]


def test_a_dict_with_a_list_of_tables_is_the_file_it_mirrors():
    """payload-step.toml as a dict: its payload_steps, a list of dicts, written as TOML tables."""
    as_dict = {"name": "payload-step", "outputs": ["csv", "figures", "report"],
               "disturbance": {"payload_steps": [{"time": 8.0, "load": 230.0},
                                                 {"time": 14.0, "load": 210.0}]},
               "figures": {"sets": ["paper", "vehicle"]}}
    from_dict = boomsim.run(as_dict)
    from_file = boomsim.run(ROOT / "assets" / "jobs" / "payload-step.toml")
    pandas.testing.assert_frame_equal(from_dict.trajectory, from_file.trajectory, check_exact=True)
    assert from_dict.trajectory.attrs["units"]["load"] == "kg"
    assert from_dict.manifest["job"]["resolved"] == from_file.manifest["job"]["resolved"]


PATH_JOB = {"name": "track", "reference": {"kind": "platform-path",
                                           "waypoints": [[-4, 13], [-2, 12]]},
            "initial": {"platform": [-4, 13]}, "simulation": {"duration": 1},
            "csv": {"columns": ["cross_track", "platform_speed"]}}


def test_derived_columns_and_their_units_from_the_metadata(tmp_path, cli):
    (tmp_path / "track.toml").write_text(boomsim.toml_text(PATH_JOB))
    done = cli("run", tmp_path / "track.toml", "--out", tmp_path / "cli", "--only", "csv")
    assert done.returncode == 0, done.stderr
    expected = read_csv(tmp_path / "cli" / "trajectory.csv")
    assert list(expected.columns[-2:]) == ["cross_track", "platform_speed"]
    run = boomsim.run(PATH_JOB)
    pandas.testing.assert_frame_equal(run.trajectory, expected, check_exact=True,
                                      check_dtype=False)
    back = boomsim.read_run(tmp_path / "cli")
    assert back.trajectory.attrs["units"]["platform_speed"] == "m/s"
    assert back.trajectory.attrs["units"]["cross_track"] == "m"
    assert back.trajectory.attrs["units"] == run.trajectory.attrs["units"]
    assert back.steps.attrs["units"] == {"t": "s", "h": "s", "order": ""}
