"""boomsim from Python as a notebook uses it (plain Python: `python3 examples/notebook.py [DIR]`,
run by ctest as python.notebook): a gain sweep, the gains that keep the platform within 5 mm of
its path for every payload, and a Bode plot. Nothing here starts a process: boomsim runs in this
one. PYTHONPATH=build/release/python in the build tree; nothing once installed."""
import concurrent.futures
import itertools
import os
import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy  # noqa: E402
import pandas  # noqa: E402

import boomsim  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "notebook-out"
os.makedirs(out, exist_ok=True)

# 1. A gain sweep from Python: law (6)'s c1 x c2 against the plant's payload on a platform path
#    (joints-only commands, as a real vehicle has them), the controller's model kept at 150 kg:
#    a mismatch it must absorb. The path's tracking is in metrics.json's "platform_path".
path_job = {
    "initial": {"platform": [4.0, 10.0]},
    "reference": {"kind": "platform-path", "waypoints": [[4.0, 10.0], [7.0, 11.0]],
                  "profile": "quintic", "max_speed": 0.4, "max_accel": 0.5, "start_time": 0.5},
    "simulation": {"duration": 16.0},
}


def tracking(c1, c2, load):
    job = dict(path_job, vehicle={"load": load},
               controller={"actuation": "joints", "c1": c1, "c2": c2, "model": {"load": 150}})
    path = boomsim.run(job).metrics["platform_path"]
    return {"c1": c1, "c2": c2, "load": load,
            "off_path_mm": 1e3 * path["cross_track"]["max_abs_after_first_second"],
            "along_mm": 1e3 * path["along_track"]["max_abs_after_first_second"]}


# boomsim.run releases the GIL while it simulates: threads run the variants on every core.
grid = itertools.product([5, 10, 20, 40], [5, 10, 20, 40], [50, 150, 300])
with concurrent.futures.ThreadPoolExecutor(len(os.sched_getaffinity(0))) as pool:
    rows = list(pool.map(lambda point: tracking(*point), grid))
sweep = pandas.DataFrame(rows)
print(sweep.pivot_table(index=["c1", "c2"], columns="load", values="off_path_mm").round(2))

# 2. Which gains keep the platform within 5 mm of the path for every payload? Five lines:
worst = sweep.groupby(["c1", "c2"])["off_path_mm"].max()
keep = worst[worst <= 5.0]
print(f"within 5 mm of the path for every payload: {len(keep)} of {len(worst)} gain pairs")
print(keep.round(3).to_string())
assert 0 < len(keep) < len(worst)  # the sweep has an answer, and it is not "any gains"

# 3. A Bode plot of the plant at the path's start: from the joint commands (joints only) to the
#    platform, the booms with 2 % modal damping.
plant = boomsim.linearize(dict(path_job, vehicle={"damping": 0.02},
                               controller={"actuation": "joints"})).plant
hz = numpy.logspace(-2, 3, 600)
response = plant.frequency_response(hz)
figure, (magnitude, phase) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
for i, name in enumerate(plant.inputs):
    for o in ("platform_x", "platform_y"):
        h = response[:, plant.outputs.index(o), i]
        label = f"{o} / {name} [{plant.units[o]}/({plant.units[name]})]"
        magnitude.loglog(hz, numpy.abs(h), label=label)
        phase.semilogx(hz, numpy.degrees(numpy.unwrap(numpy.angle(h))), label=label)
magnitude.set_ylabel("magnitude")
phase.set_ylabel("phase [deg]")
phase.set_xlabel("frequency [Hz]")
magnitude.legend(fontsize="small")
for mode in plant.modes().itertuples():
    magnitude.axvline(mode.frequency_hz, color="grey", linewidth=0.5)
figure.savefig(os.path.join(out, "bode_plant.png"), dpi=100)
print(f"wrote {os.path.join(out, 'bode_plant.png')}; plant modes [Hz]: "
      + ", ".join(f"{f:.3g}" for f in plant.modes()["frequency_hz"]))
