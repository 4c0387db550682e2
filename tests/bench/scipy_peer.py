#!/usr/bin/env python3
"""The peer a user would otherwise write: the paper's model and law (6) with SciPy's solve_ivp.

Same work as tests/bench/simulate_bench.cc: the paper job (printed equations, c1 = c2 = 20,
rtol 1e-8, atol 1e-10, samples every 0.01 s from dense output), and the same with only Q1, Q2
applied. Needs Debian's python3-scipy; not part of the test suite.

usage: /usr/bin/python3 tests/bench/scipy_peer.py [--method BDF] [--joints-duration 2]
"""
import argparse
import time

import numpy as np
from scipy.integrate import solve_ivp

l1, l2, m1, m2, m, g, EI1, EI2 = 7.5, 8.5, 650.0, 550.0, 150.0, 9.8, 6e8, 5e8
c1 = c2 = 20.0
pi = np.pi
N = np.diag([EI1 * pi**4 / (2 * l1**3), 8 * EI1 * pi**4 / l1**3,
             EI2 * pi**4 / (2 * l2**3), 8 * EI2 * pi**4 / l2**3])


def matrices(x1, x2):
    d = x1[0] - x1[1]
    s, c = np.sin(d), np.cos(d)
    G = np.array([[(m1 / 3 + m2 + m) * l1**2, (m2 / 2 + m) * l1 * l2 * c],
                  [(m2 / 2 + m) * l1 * l2 * c, (m2 / 3 + m) * l2**2]])
    H = np.array([[m1 * l1 / pi, -0.5 * m1 * l1 / pi, 2 * m2 * l1 / pi * c, 0],
                  [0, 0, m2 * l2 / pi, -0.5 * m2 * l2 / pi]])
    M = np.diag([m1 / 2, m1 / 2, m2 / 2, m2 / 2])
    Mbar = np.block([[G, H], [H.T, M]])
    U = np.array([[0, (m2 / 2 + m) * l1 * l2 * s], [-0.5 * (m2 + m) * l1 * l2 * s, 0]])
    V = np.array([[0, 0, -2 * m2 * l1 * s / pi, 0], [0, 0, 0, 0]])
    Vbar = np.block([[U, np.zeros((2, 4))], [V.T, np.zeros((4, 4))]])
    Nbar = np.block([[np.zeros((2, 2)), np.zeros((2, 4))], [np.zeros((4, 2)), N]])
    R = np.array([2 / pi * m2 * l1 * s * (x2[0] + x2[1]) * x2[4]
                  + (m1 / 2 + m2 + m) * g * l1 * np.cos(x1[0]),
                  (m2 / 2 + m) * g * l2 * np.cos(x1[1])])
    Rbar = np.concatenate([R, np.zeros(4)])
    return Mbar, Vbar @ x2**2 + Nbar @ x1 + Rbar


def reference(t):
    r = np.array([2 * pi / 3, pi * t / 180, 0, 0, 0, 0])
    rd = np.array([0, pi / 180, 0, 0, 0, 0])
    return r, rd, np.zeros(6)


def control(t, x1, x2, joints):
    Mbar, h = matrices(x1, x2)
    r, rd, rdd = reference(t)
    z1 = x1 - r
    z2 = x2 + c1 * z1 - rd
    Q = Mbar @ (-z1 - c2 * z2 - c1 * (x2 - rd) + rdd) + h
    if joints:
        Q[2:] = 0
    return Q, Mbar, h, z1, z2


def rhs(t, y, joints):
    x1, x2 = y[:6], y[6:]
    Q, Mbar, h, _, _ = control(t, x1, x2, joints)
    return np.concatenate([x2, np.linalg.solve(Mbar, Q - h)])


def derived(sol, joints):
    """What trajectory.csv holds beyond the state: applied Q, reference, platform, energy, V2."""
    rows = []
    for k, t in enumerate(sol.t):
        x1, x2 = sol.y[:6, k], sol.y[6:, k]
        Q, Mbar, _, z1, z2 = control(t, x1, x2, joints)
        r, _, _ = reference(t)
        xy = [l1 * np.cos(x1[0]) + l2 * np.cos(x1[1]), l1 * np.sin(x1[0]) + l2 * np.sin(x1[1])]
        xy_ref = [l1 * np.cos(r[0]) + l2 * np.cos(r[1]), l1 * np.sin(r[0]) + l2 * np.sin(r[1])]
        energy = (0.5 * x2 @ Mbar @ x2 + (m1 / 2 + m2 + m) * g * l1 * np.sin(x1[0])
                  + (m2 / 2 + m) * g * l2 * np.sin(x1[1]) + 0.5 * x1[2:] @ N @ x1[2:])
        rows.append(np.concatenate([[t], x1, x2, Q, r, x1[:2] - r[:2], xy, xy_ref,
                                    np.subtract(xy, xy_ref), [energy, 0.5 * (z1 @ z1 + z2 @ z2)]]))
    return np.array(rows)


def run(duration, joints, method, with_derived=False):
    y0 = np.zeros(12)
    y0[0], y0[1] = 2 * pi / 3, 0.52
    t_eval = np.linspace(0, duration, int(round(duration / 0.01)) + 1)
    start = time.perf_counter()
    sol = solve_ivp(rhs, (0, duration), y0, method=method, t_eval=t_eval, rtol=1e-8, atol=1e-10,
                    args=(joints,))
    integrated = time.perf_counter()
    if with_derived:
        derived(sol, joints)
    return integrated - start, time.perf_counter() - start, sol


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--method", default="BDF")
    ap.add_argument("--joints-duration", type=float, default=2.0,
                    help="simulated seconds of the joints-only job (the full 20 s takes minutes)")
    ap.add_argument("--repeats", type=int, default=5, help="runs of the paper job; best printed")
    a = ap.parse_args()
    runs = [run(20.0, False, a.method, with_derived=True) for _ in range(a.repeats)]
    best = min(runs, key=lambda r: r[0])
    median = sorted(r[0] for r in runs)[len(runs) // 2]
    print(f"scipy {a.method} paper job (20 s): integration best {best[0] * 1e3:.1f} ms, median "
          f"{median * 1e3:.1f} ms of {a.repeats}; with the CSV's derived columns best "
          f"{min(r[1] for r in runs) * 1e3:.1f} ms; {best[2].nfev} rhs evals, "
          f"theta2(20) = {best[2].y[1, -1]:.12f}")
    _, wall, sol = run(a.joints_duration, True, a.method)
    print(f"scipy {a.method} joints-only job ({a.joints_duration:g} s): {wall:.2f} s, "
          f"{sol.nfev} rhs evals, status {sol.status}; x{20 / a.joints_duration:g} for 20 s: "
          f"{wall * 20 / a.joints_duration:.1f} s")


if __name__ == "__main__":
    main()
