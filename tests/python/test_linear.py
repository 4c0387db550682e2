"""boomsim.linearize (python/boomsim/_linear.py, python/linear_binding.cc): the same matrices and
poles as linear.json of `boomsim linearize`, the paper loop's −20 ± 1i six-fold, the poles
against numpy's eigenvalues, and the frequency response against the analytic loop."""
import json
import math

import numpy
import pytest

import boomsim
from conftest import ROOT


def test_the_matrices_and_poles_are_those_of_linear_json(tmp_path, cli):
    done = cli("linearize", "--at", "5", "--out", tmp_path / "lin")
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "lin" / "linear.json") as f:
        written = json.load(f)
    model = boomsim.linearize(None, t=5.0)
    for system, name in ((model, "closed_loop"), (model.plant, "plant")):
        for matrix in "ABCD":
            numpy.testing.assert_array_equal(getattr(system, matrix),
                                             numpy.array(written[name][matrix]).reshape(
                                                 getattr(system, matrix).shape))
        assert system.states == [s["name"] for s in written[name]["states"]]
        assert system.inputs == [s["name"] for s in written[name]["inputs"]]
        assert system.outputs == [s["name"] for s in written[name]["outputs"]]
        poles = numpy.array([complex(re, im) for re, im in written[name]["poles"]])
        numpy.testing.assert_array_equal(system.poles(), poles)
        modes = system.modes()
        assert len(modes) == len(written[name]["modes"])
        for (_, row), mode in zip(modes.iterrows(), written[name]["modes"]):
            assert row["frequency_hz"] == mode["frequency_hz"]
            assert row["damping"] == mode["damping"]
    assert model.t == 5.0


def test_the_paper_loop_is_minus_20_plus_minus_1i_six_fold():
    model = boomsim.linearize()
    poles = model.poles()
    assert len(poles) == 12
    for target in (complex(-20, 1), complex(-20, -1)):
        near = [p for p in poles if abs(p - target) < 1e-6 * abs(target)]
        assert len(near) == 6, poles
    modes = model.modes()
    assert len(modes) == 6
    assert modes["frequency_hz"].to_numpy() == pytest.approx(math.sqrt(401) / (2 * math.pi),
                                                             rel=1e-6)
    assert modes["damping"].to_numpy() == pytest.approx(20 / math.sqrt(401), rel=1e-6)
    # Independently of Eigen's eigensolver.
    numpy.testing.assert_allclose(numpy.sort_complex(numpy.linalg.eigvals(model.A)),
                                  numpy.sort_complex(poles), rtol=1e-9)


def test_the_loop_tracks_its_reference_at_every_frequency():
    """Law (6) with an exact model tracks exactly: from r_j to θ_j the response is 1 at every
    frequency (docs/LINEAR.md)."""
    model = boomsim.linearize()
    hz = numpy.logspace(-2, 2, 9)
    response = model.frequency_response(hz)
    assert response.shape == (9, len(model.outputs), len(model.inputs))
    for k, name in enumerate(("theta1", "theta2")):
        j = model.outputs.index(name)
        numpy.testing.assert_allclose(response[:, j, k], 1, atol=1e-6)
    assert model.units["theta1"] == "rad" and model.plant.units["Q1"] == "N m"
    assert model.plant.units["Q3"] == "N"


def test_a_time_outside_the_run_is_refused():
    with pytest.raises(ValueError, match="from 0 to the job's duration"):
        boomsim.linearize(None, t=-1)
    with pytest.raises(boomsim.JobError):
        boomsim.linearize({"controller": {"c2": -1}})


def test_a_hydraulic_job_has_the_cylinders_states():
    lin = boomsim.linearize(ROOT / "assets" / "jobs" / "hydraulic.toml")
    assert lin.A.shape == (18, 18) and lin.plant.A.shape == (18, 18)
    assert lin.states[12:] == ["p1A", "p1B", "p2A", "p2B", "u1", "u2"]
    assert lin.units["p1A"] == "Pa"
    assert lin.plant.inputs == ["U1", "U2"]
    assert any("inner force loop" in note for note in lin.notes)
    assert (numpy.real(lin.poles()) < 0).all()  # the example's loop holds its start
