"""boomsim.linearize: the plant and the closed loop of a job linearised at T s of its run, by the
same C++ as `boomsim linearize` (sim/linearize.h; docs/LINEAR.md), as numpy arrays."""
import numpy
import pandas

from . import _boomsim
from ._job import load


class Linear:
    """x' = A x + B u, y = C x + D u (deviations from the operating point): .A .B .C .D numpy
    arrays, .states .inputs .outputs their signals' names and .units {name: SI unit}; .poles()
    and .modes() as linear.json gives them; .frequency_response(hz)."""

    def __init__(self, system):
        for name in "ABCD":
            setattr(self, name, numpy.asarray(system[name]))
        self.states = [n for n, _ in system["states"]]
        self.inputs = [n for n, _ in system["inputs"]]
        self.outputs = [n for n, _ in system["outputs"]]
        self.units = {n: u for n, u in system["states"] + system["inputs"] + system["outputs"]}
        self._poles = numpy.asarray(system["poles"], dtype=complex)
        self._modes = numpy.asarray(system["modes"]).reshape(-1, 3)

    def poles(self):
        """The eigenvalues of A, sorted by |λ| then Im λ (as linear.json lists them)."""
        return self._poles.copy()

    def modes(self):
        """One row per mode (of a complex pair, the one with Im λ > 0): frequency_hz (|λ|/2π),
        damping (ζ = −Re λ/|λ|) and damped_frequency_hz (Im λ/2π)."""
        return pandas.DataFrame({"frequency_hz": self._modes[:, 0], "damping": self._modes[:, 2],
                                 "damped_frequency_hz": self._modes[:, 1]})

    def frequency_response(self, hz):
        """H(i 2π f) = C (i 2π f I − A)⁻¹ B + D: a complex array [frequency, output, input]."""
        hz = numpy.atleast_1d(numpy.asarray(hz, dtype=float))
        eye = numpy.eye(self.A.shape[0])
        return numpy.array([self.C @ numpy.linalg.solve(2j * numpy.pi * f * eye - self.A, self.B)
                            + self.D for f in hz])

    def __repr__(self):
        return (f"<boomsim.Linear {len(self.states)} states, inputs {self.inputs}, "
                f"outputs {self.outputs}>")


class Linearization(Linear):
    """The closed loop from the reference (its A, B, C, D, state ξ = y − E1 r − E2 ṙ) with .plant
    (a Linear from the joint commands), .E1 .E2, the operating point .t .y .input, and .notes."""

    def __init__(self, model):
        super().__init__(model["loop"])
        self.plant = Linear(model["plant"])
        self.E1 = numpy.asarray(model["loop_E1"])
        self.E2 = numpy.asarray(model["loop_E2"])
        self.t = model["t"]
        self.y = numpy.asarray(model["y"])
        self.input = numpy.asarray(model["input"])
        self.notes = list(model["notes"])


def linearize(job=None, t=0.0):
    """The job's closed loop (and .plant) linearised at t s of its run (0 ≤ t ≤ its duration;
    the run is simulated to t), with the GIL released meanwhile."""
    loaded = load(job)
    if not 0 <= t <= loaded.duration:
        raise ValueError(f"t = {t} s: accepted: from 0 to the job's duration, {loaded.duration} s")
    return Linearization(_boomsim.linearize(loaded, float(t)))
