"""boomsim.run(controller=f) (python/controller_binding.cc, sim/plugin_law's HostLaw): a Python
law in the job's place, checked against the built-in PD it reimplements (the same trajectory, bit
for bit, integral state included), called once a tick, and its faults reported as a C plug-in's
are: what it raised (as the error's cause), a wrong Q, NaN, no sample_period."""
import math

import numpy
import pandas
import pytest

import boomsim

KP, KD, KI = (2e7, 1e7), (2e6, 1e6), (4e6, 2e6)
PERIOD, DURATION = 0.001, 2.0

# The built-in PD on the chord angles, sampled: what the Python laws below reimplement.
PD_JOB = f"""
name = "pd-sampled"
[controller]
kind = "pd"
actuation = "joints"
torque_map = "chord"
gravity_compensation = false
kp = [{KP[0]}, {KP[1]}]
kd = [{KD[0]}, {KD[1]}]
sample_period = {PERIOD}
[simulation]
duration = {DURATION}
"""


def with_integral(job):
    return job.replace("kd = [", f"ki = [{KI[0]}, {KI[1]}]\nkd = [")


def pd(t, measured, reference):
    e = reference[:2] - measured[:2]
    e_dot = reference[6:8] - measured[6:8]
    return numpy.array(KP) * e + numpy.array(KD) * e_dot


class PdWithIntegral:
    """kind = "pd" with ki: the integral as it was before this tick, then this tick's error
    added (the built-in's discrete integrator)."""

    def __init__(self):
        self.integral = numpy.zeros(2)
        self.calls = 0
        self.times = []

    def __call__(self, t, measured, reference):
        self.calls += 1
        self.times.append(t)
        e = reference[:2] - measured[:2]
        q = pd(t, measured, reference) + numpy.array(KI) * self.integral
        self.integral += PERIOD * e
        return numpy.concatenate([q, numpy.zeros(4)])


def test_a_python_pd_gives_the_builtin_pds_trajectory_bit_for_bit():
    builtin = boomsim.run(PD_JOB)
    python = boomsim.run(PD_JOB, controller=pd)
    pandas.testing.assert_frame_equal(python.trajectory, builtin.trajectory, check_exact=True)
    # It moved: the law is applied, not ignored.
    assert python.trajectory["theta2"].abs().max() > 0.01


def test_a_law_with_state_is_called_once_a_tick_in_order():
    law = PdWithIntegral()
    python = boomsim.run(with_integral(PD_JOB), controller=law)
    builtin = boomsim.run(with_integral(PD_JOB))
    pandas.testing.assert_frame_equal(python.trajectory, builtin.trajectory, check_exact=True)
    ticks = round(DURATION / PERIOD)
    assert law.calls == ticks
    assert law.times == [pytest.approx(k * PERIOD, abs=1e-12) for k in range(ticks)]
    # The integral mattered: without it the run is another one.
    assert not boomsim.run(PD_JOB).trajectory.equals(python.trajectory)


def test_the_run_records_which_law_ran(tmp_path):
    run = boomsim.run(PD_JOB, controller=pd, out=tmp_path / "out", outputs=("csv", "report"))
    name = f"the Python callable {__name__}.pd"
    assert run.manifest["controller_plugin"]["host_law"] == name
    assert name in (tmp_path / "out" / "report.html").read_text()
    resolved = (tmp_path / "out" / "job.resolved.toml").read_text()
    assert name in resolved and "cannot run that law again" in resolved


def test_what_the_law_raises_fails_the_run_and_is_its_cause():
    def law(t, measured, reference):
        if t >= 0.5:
            raise ZeroDivisionError("the law's own bug")
        return pd(t, measured, reference)

    with pytest.raises(boomsim.SimulationError) as failed:
        boomsim.run(PD_JOB, controller=law)
    message = str(failed.value)
    assert "t = 0.500000 s" in message and ".law" in message
    assert "it raised ZeroDivisionError: the law's own bug" in message
    assert isinstance(failed.value.__cause__, ZeroDivisionError)
    assert failed.value.exit_code == 3


@pytest.mark.parametrize("returned, expected", [
    ([1.0, 2.0, 3.0], "not 2 or 6 numbers"),
    ("Q", "not 2 or 6 numbers"),
    ([math.nan, 0.0], "Q[0] = nan"),
    ([0.0, math.inf, 0, 0, 0, 0], "Q[1] = inf"),
])
def test_a_law_that_returns_no_q_fails_the_run_naming_what_it_returned(returned, expected):
    with pytest.raises(boomsim.SimulationError, match="Python callable") as failed:
        boomsim.run(PD_JOB, controller=lambda t, m, r: returned)
    assert expected in str(failed.value)


def test_full_actuation_takes_six_numbers_only():
    job = f"[controller]\nsample_period = {PERIOD}\n[simulation]\nduration = 0.1\n"  # the paper's
    with pytest.raises(boomsim.SimulationError, match=r"not 6 numbers \(Q1..Q6\)"):
        boomsim.run(job, controller=lambda t, m, r: numpy.zeros(2))


def test_a_continuous_job_or_no_callable_is_refused_before_it_runs():
    continuous = PD_JOB.replace(f"sample_period = {PERIOD}\n", "")
    with pytest.raises(ValueError, match=r"\[controller\] sample_period"):
        boomsim.run(continuous, controller=pd)
    with pytest.raises(TypeError, match="callable"):
        boomsim.run(PD_JOB, controller=42)


def test_ctrl_c_in_the_law_stops_the_run_as_keyboard_interrupt():
    def law(t, measured, reference):
        if t >= 0.01:
            raise KeyboardInterrupt
        return pd(t, measured, reference)

    with pytest.raises(KeyboardInterrupt):
        boomsim.run(PD_JOB, controller=law)
