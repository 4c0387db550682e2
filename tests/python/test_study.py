"""boomsim.study and boomsim.read_study (python/boomsim/_study.py, python/study_binding.cc): the
same summary as `boomsim study run` writes for the same study file, failures with their
messages, bad studies as JobError."""
import pandas
import pytest

import boomsim

STUDY = """name = "small"
outputs = ["metrics"]
metrics = ["settling_time.theta2", "peak_abs_Q.Q2"]

[job.simulation]
duration = 2.0

[[grid]]
key = "controller.c1"
values = [10, 20]

[[grid]]
key = "simulation.max_steps"
values = [5, 100000]
"""


def test_the_summary_equals_the_cli_study(tmp_path, cli):
    path = tmp_path / "small.toml"
    path.write_text(STUDY)
    done = cli("study", "run", path, "--out", tmp_path / "cli", "--jobs", "1")
    assert done.returncode == 0, done.stderr
    summary = boomsim.study(path, out=tmp_path / "py", jobs=2)
    expected = pandas.read_csv(tmp_path / "cli" / "summary.csv", float_precision="round_trip")
    pandas.testing.assert_frame_equal(summary.drop(columns="message"), expected, check_exact=True)
    # The last axis fastest: max_steps = 5 fails, for either c1.
    assert list(summary["status"]) == ["FAILED", "ok", "FAILED", "ok"]
    failed = summary[summary["status"] == "FAILED"]
    assert all(failed["message"].str.contains("simulation.max_steps = 5"))
    assert all(summary[summary["status"] == "ok"]["message"] == "")
    assert set(summary["controller.c1"]) == {10, 20}
    assert (tmp_path / "py" / "report.html").exists()
    again = boomsim.read_study(tmp_path / "py")
    pandas.testing.assert_frame_equal(again, summary)
    assert again.attrs["units"]["controller.c1"] == "1/s"  # summary.csv-metadata.json's
    assert again.attrs["units"]["message"] == ""


def test_a_study_string_and_a_bad_one(tmp_path):
    summary = boomsim.study(STUDY.replace("[5, 100000]", "[100000]"), out=tmp_path / "s", jobs=1)
    assert list(summary["status"]) == ["ok", "ok"]
    with pytest.raises(boomsim.JobError) as error:
        boomsim.study(STUDY.replace("controller.c1", "controller.c9"), out=tmp_path / "bad")
    assert any(key.startswith("grid") or "c9" in message or "c9" in key
               for _, _, _, key, message in error.value.problems)
    assert not (tmp_path / "bad").exists()


def test_a_folder_holding_another_study_is_refused(tmp_path):
    boomsim.study(STUDY.replace("[5, 100000]", "[100000]"), out=tmp_path / "s", jobs=1)
    with pytest.raises(RuntimeError, match="small"):
        boomsim.study(STUDY.replace("[10, 20]", "[30]"), out=tmp_path / "s", jobs=1)
    assert len(boomsim.read_study(tmp_path / "s")) == 2  # left as it was
