#!/usr/bin/env python3
"""Python's boomsim.run against the CLI for the paper job (a benchmark: prints numbers, asserts
nothing). Each figure is the median wall time of N runs on this machine:

  the CLI          `boomsim run --out DIR --only csv` (a process: start, parse, simulate, the
                   CSV files, metrics, manifest, each file synced)
  run(out=DIR)     the same outputs into the same kind of folder, in this process
  run()            in memory: simulate, metrics, the manifest's header; nothing written
  import boomsim   once, in a fresh interpreter
  threads          4·CPUs runs of run() one after another, then on a thread per CPU (the GIL is
                   released while a run computes): the wall times of both
  controller=      a 10 s run of the paper's vehicle with a joint PD sampled at 1 kHz (10 000
                   ticks): the built-in kind = "pd" and the same PD as a Python callable
                   (numpy), the same trajectory to the bit; the cost per tick is the difference
                   over the ticks, split into the Python PD's own time (called from Python)
                   and the crossing (the GIL taken, the arrays in and Q out)

  PYTHONPATH=build/release/python python3 tests/bench/python_run_bench.py [N] [BOOMSIM]
"""
import os
import concurrent.futures
import statistics
import subprocess
import sys
import tempfile
import time

import boomsim

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def median_ms(action, n):
    times = []
    for i in range(n):
        start = time.perf_counter()
        action(i)
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    binary = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "build", "release", "boomsim")
    with tempfile.TemporaryDirectory() as tmp:
        def cli(i):
            subprocess.run([binary, "run", "--out", os.path.join(tmp, f"cli{i}"), "--only", "csv"],
                           check=True, capture_output=True)

        def to_folder(i):
            boomsim.run(None, out=os.path.join(tmp, f"py{i}"))

        boomsim.run()  # warm: the first call loads nothing more, but pays the page faults
        figures = {
            "boomsim run --only csv (CLI)": median_ms(cli, n),
            "boomsim.run(out=DIR) (csv)": median_ms(to_folder, n),
            "boomsim.run() (in memory)": median_ms(lambda i: boomsim.run(), n),
        }
    code = "import time; t = time.perf_counter(); import boomsim; print(time.perf_counter() - t)"
    imports = [float(subprocess.run([sys.executable, "-c", code], check=True, text=True,
                                    capture_output=True, env=os.environ).stdout) for _ in range(5)]
    figures["import boomsim (once)"] = 1e3 * statistics.median(imports)
    print(f"paper job (20 s simulated, 2001 samples), median of {n} runs:")
    for name, ms in figures.items():
        print(f"  {name:32s} {ms:8.1f} ms")
    cpus = len(os.sched_getaffinity(0))
    runs = 4 * cpus
    start = time.perf_counter()
    for _ in range(runs):
        boomsim.run()
    serial = time.perf_counter() - start
    start = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(cpus) as pool:
        list(pool.map(lambda _: boomsim.run(), range(runs)))
    threaded = time.perf_counter() - start
    print(f"{runs} runs of run(): {1e3 * serial:.0f} ms one after another, "
          f"{1e3 * threaded:.0f} ms on {cpus} threads ({serial / threaded:.2f}x)")

    controller_costs(n)


PD_JOB = """
[controller]
kind = "pd"
actuation = "joints"
torque_map = "chord"
gravity_compensation = false
kp = [2e7, 1e7]
kd = [2e6, 1e6]
sample_period = 0.001
[simulation]
duration = 10
"""
TICKS = 10000


def controller_costs(n):
    import numpy
    kp, kd = numpy.array([2e7, 1e7]), numpy.array([2e6, 1e6])

    def pd(t, measured, reference):
        return kp * (reference[:2] - measured[:2]) + kd * (reference[6:8] - measured[6:8])

    job = boomsim.load_job(PD_JOB)
    rounds = max(3, n // 4)
    builtin = median_ms(lambda i: boomsim.run(job), rounds)
    python = median_ms(lambda i: boomsim.run(job, controller=pd), rounds)
    m, r = numpy.zeros(12), numpy.zeros(18)
    direct = 1e6 * min(timeit_once(lambda: pd(0.0, m, r), TICKS) for _ in range(5))
    tick = 1e3 * (python - builtin) / TICKS
    print(f"controller= (10 s at 1 kHz, {TICKS} ticks), median of {rounds} runs:")
    print(f"  built-in kind = \"pd\"             {builtin:8.1f} ms")
    print(f"  controller=pd (numpy)            {python:8.1f} ms  (+{tick:.1f} us a tick: the law "
          f"{direct:.1f} us, the crossing {tick - direct:.1f} us)")


def timeit_once(action, calls):
    start = time.perf_counter()
    for _ in range(calls):
        action()
    return (time.perf_counter() - start) / calls


if __name__ == "__main__":
    main()
