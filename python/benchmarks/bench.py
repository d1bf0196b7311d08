#!/usr/bin/env python3
"""Benchmarks of the Python package against the Rust core, in one process, same threads.

    pip install ./python "dask[distributed]"       # a release wheel
    python python/benchmarks/bench.py              # all; --only scalar|batch|study|roverdevkit

1. scalar: the per-call overhead of a scalar load-equilibrium solve from Python
   (`Wheel.equilibrium`, returning an `Equilibrium`) against the same solve in a Rust loop
   (`rover_mdo._core._bench.rust_equilibrium_seconds`), optimal wheel on KLS-1, 48 N, slip 0.5:
   400 alternating blocks of 1000 calls, the median of the per-block differences.
2. batch: 10^6 load-equilibrium solves (slips 0.05-0.9 x loads 20-80 N) by
   `Wheel.equilibrium_batch` against the same solves in a Rust `par_iter` into a `Vec`
   (`_bench.rust_equilibrium_batch_seconds`), on the same number of rayon threads.
   Both thread counts run in one pass each (1, then 2 or --threads), alternating, so that
   the scaling is measured under one load.
3. roverdevkit: the same load equilibrium (wheel, soil, load and slip) by RoverDevKit's
   `single_wheel_forces` (Bekker-Wong with Brent's method on the entry angle; the
   `roverdevkit` package, if importable, e.g. with its source folder on PYTHONPATH; skipped
   otherwise) and by `Wheel.equilibrium`, in alternating blocks in this process. The soil is
   a Bekker one both models read alike (Lunar Sourcebook nominal regolith: n 1, kc 1.4 kN m^-2,
   kphi 820 kN m^-3, c 0.17 kPa, phi 46 deg, K 1.8 cm) and theta_m = (0.4 + 0.2 s) theta_f in
   both; the two models still differ (RoverDevKit has no bulldozing term and integrates by a
   100-point trapezoid), so their sinkages and drawbar pulls are printed beside the times.
4. study: the dynamic-fidelity optimization of the default study (50 x 10, five states,
   40 s drives) in process (`Study.optimize`, rayon on all cores) against a `LocalCluster`
   of 2 worker processes of 1 thread (`rover_mdo.distributed.minimize`), checked
   bit-identical.

Each figure is the median of the repeats; the passes alternate the two sides so that a
change of the machine's load falls on both. The load average is printed before and after:
on a shared machine, compare the ratios, not the absolute times.
"""

import argparse
import os
import statistics
import time

import numpy as np

import rover_mdo
from rover_mdo import _core


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def scalar(blocks, calls):
    # Short alternating blocks (Python, then the same calls in Rust), so that both sides of
    # each difference see the same machine load; the median of the per-block differences.
    w = rover_mdo.Wheel(0.06, 0.10, "kls1")
    eq = w.equilibrium
    py, rust, diff = [], [], []
    for _ in range(blocks):
        t = time.perf_counter()
        for _ in range(calls):
            eq(48.0, 0.5)
        p = (time.perf_counter() - t) / calls
        r = _core._bench.rust_equilibrium_seconds(w, 48.0, 0.5, 0.0, calls)
        py.append(p)
        rust.append(r)
        diff.append(p - r)
    p, r, d = statistics.median(py), statistics.median(rust), statistics.median(diff)
    q1, _, q3 = statistics.quantiles(diff, n=4)
    print(f"scalar solve: Python {p * 1e6:.3f} us/call, Rust {r * 1e6:.3f} us/call; overhead median "
          f"{d * 1e6:.3f} us (quartiles {q1 * 1e6:.3f}-{q3 * 1e6:.3f} us) over {blocks} alternating blocks of "
          f"{calls} calls; target <= 2 us")


def batch(repeats, n, threads):
    w = rover_mdo.Wheel(0.06, 0.10, "kls1")
    slips = np.tile(np.linspace(0.05, 0.9, 1000), n // 1000)
    loads = np.repeat(np.linspace(20.0, 80.0, n // 1000), 1000)
    beta = np.zeros(n)
    lists = (loads.tolist(), slips.tolist(), beta.tolist())
    counts = sorted({1, threads})
    py = {c: [] for c in counts}
    rust = {c: [] for c in counts}
    first = None
    for _ in range(repeats):
        for c in counts:
            t = time.perf_counter()
            out = w.equilibrium_batch(loads, slips, threads=c)
            py[c].append(time.perf_counter() - t)
            rust[c].append(_core._bench.rust_equilibrium_batch_seconds(w, *lists, threads=c))
            assert (out["status"] == "ok").all()
            if first is None:
                first = out["drawbar_pull_n"]
            assert np.array_equal(first, out["drawbar_pull_n"]), "results depend on the thread count"
    for c in counts:
        p, r = statistics.median(py[c]), statistics.median(rust[c])
        print(f"batch of {n} solves on {c} threads: Python {p:.3f} s ({p / n * 1e6:.3f} us/point), "
              f"Rust {r:.3f} s ({r / n * 1e6:.3f} us/point); Python at {100 * r / p:.1f} % of the Rust "
              f"throughput (median of {repeats}; target >= 90 %)")
    if len(counts) == 2:
        lo, hi = counts
        print(f"batch scaling {lo} -> {hi} threads: Python {statistics.median(py[lo]) / statistics.median(py[hi]):.2f}x, "
              f"Rust {statistics.median(rust[lo]) / statistics.median(rust[hi]):.2f}x (bit-identical; target >= 1.8x)")


def roverdevkit(blocks, calls):
    try:
        from roverdevkit.terramechanics import bekker_wong as bw
    except ImportError as e:
        print(f"roverdevkit: skipped ({e})")
        return
    radius, width, load, slip = 0.06, 0.10, 48.0, 0.5
    rdk_soil = bw.SoilParameters(n=1.0, k_c=1.4, k_phi=820.0, cohesion_kpa=0.17, friction_angle_deg=46.0,
                                 shear_modulus_k_m=0.018)
    rdk_wheel = bw.WheelGeometry(radius_m=radius, width_m=width)
    soil = rover_mdo.Soil(name="lunar-sourcebook", law="bekker", n=1.0, kc=1400.0, kphi=820e3, cohesion_pa=170.0,
                          friction_angle_deg=46.0, shear_modulus_x_m=0.018, bulk_density_kg_m3=1600.0)
    w = rover_mdo.Wheel(radius, width, soil, contact=rover_mdo.Contact(a0=0.4, a1=0.2))
    ours = w.equilibrium(load, slip)
    theirs = bw.single_wheel_forces(rdk_wheel, rdk_soil, load, slip)
    eq = w.equilibrium
    swf = bw.single_wheel_forces
    a, b = [], []
    for _ in range(blocks):
        t = time.perf_counter()
        for _ in range(max(1, calls // 100)):
            swf(rdk_wheel, rdk_soil, load, slip)
        a.append((time.perf_counter() - t) / max(1, calls // 100))
        t = time.perf_counter()
        for _ in range(calls):
            eq(load, slip)
        b.append((time.perf_counter() - t) / calls)
    ra, rb = statistics.median(a), statistics.median(b)
    print(f"one load equilibrium, r {radius} m, b {width} m, {load} N, slip {slip}: RoverDevKit single_wheel_forces "
          f"{ra * 1e6:.1f} us, rover_mdo Wheel.equilibrium {rb * 1e6:.3f} us: {ra / rb:.0f}x (medians of {blocks} "
          f"alternating blocks; target >= 500x)")
    print(f"  sinkage {theirs.sinkage_m * 1e3:.3f} / {ours.sinkage_m * 1e3:.3f} mm, drawbar pull "
          f"{theirs.drawbar_pull_n:.3f} / {ours.drawbar_pull_n:.3f} N, torque {theirs.driving_torque_nm:.4f} / "
          f"{ours.torque_nm:.4f} N m (RoverDevKit / rover_mdo)")


def study(repeats):
    from dask.distributed import Client, LocalCluster

    from rover_mdo import distributed

    s = rover_mdo.Study({"optimization": {"fidelity": "dynamic"}})
    inproc, dask = [], []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c, Client(c) as cl:
        cl.wait_for_workers(2)
        distributed.evaluate(s, [[0.06, 0.1], [0.05, 0.08]], cl)  # workers import and build once
        for _ in range(repeats):
            t = time.perf_counter()
            ref = s.optimize()
            inproc.append(time.perf_counter() - t)
            t = time.perf_counter()
            opt = distributed.minimize(s, cl)
            dask.append(time.perf_counter() - t)
            assert opt.state_json() == ref["state"], "the distributed run differs from the in-process one"
    a, b = statistics.median(inproc), statistics.median(dask)
    print(f"dynamic-fidelity optimization of the default study ({s.pop_size} x {s.n_gen}): in process "
          f"({os.cpu_count()} rayon threads) {a:.2f} s, 2-worker LocalCluster {b:.2f} s; ratio cluster/in-process "
          f"{b / a:.3f} (median of {repeats}; bit-identical)")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--only", choices=["scalar", "batch", "study", "roverdevkit"])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--n", type=int, default=1_000_000)
    a = p.parse_args()
    print(f"rover_mdo {rover_mdo.__version__}, {os.cpu_count()} cores, load average {load()}")
    if a.only in (None, "scalar"):
        scalar(400, 1000)
    if a.only in (None, "batch"):
        batch(max(3, a.repeats // 2), a.n, a.threads)
    if a.only in (None, "roverdevkit"):
        roverdevkit(50, 2000)
    if a.only in (None, "study"):
        study(3)
    print(f"load average {load()}")


if __name__ == "__main__":
    main()
