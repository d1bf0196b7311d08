"""Dask: batches and the optimization on a 2-worker LocalCluster, bit-identical to the
in-process run, also when a worker dies mid-run."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import rover_mdo
from rover_mdo import distributed
from rover_mdo.pymoo import WheelDesignProblem


def same_bits(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


def test_a_batch_on_the_cluster_equals_the_in_process_batch(client, small_study):
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.uniform(0.01, 0.15, 37), rng.uniform(0.01, 0.2, 37)])
    f, g = small_study.evaluate(x)
    for chunk in (None, 1, 5, 100):
        fd, gd = distributed.evaluate(small_study, x, client, chunk_size=chunk)
        assert same_bits(f, fd) and same_bits(g, gd), chunk
    with pytest.raises(ValueError, match="chunk_size = 0"):
        distributed.evaluate(small_study, x, client, chunk_size=0)


def test_the_distributed_optimization_equals_the_in_process_one(client, dynamic_study):
    reference = dynamic_study.optimize()
    opt = distributed.minimize(dynamic_study, client)
    assert opt.state_json() == reference["state"]
    assert opt.n_eval == dynamic_study.pop_size * dynamic_study.n_gen


def test_killing_a_worker_mid_run_changes_nothing(client, dynamic_study):
    reference = dynamic_study.optimize()
    pids = client.run(os.getpid)
    address, victim = sorted(pids.items())[0]
    kill = {}

    def kill_while_it_works(opt):
        # After the first generation, a watcher kills the worker process with SIGKILL as soon
        # as the scheduler has one of the next generation's chunks on it.
        if opt.generation != 1 or kill:
            return

        def watch():
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                if client.processing(workers=[address]).get(address):
                    kill["generation"] = opt.generation
                    os.kill(victim, signal.SIGKILL)
                    return
                time.sleep(0.001)

        kill["thread"] = threading.Thread(target=watch, daemon=True)
        kill["thread"].start()

    opt = distributed.minimize(dynamic_study, client, chunk_size=1, callback=kill_while_it_works)
    kill["thread"].join(timeout=60)
    # The worker died with chunks of a generation on it, before the run's last generation.
    assert kill.get("generation", dynamic_study.n_gen) < dynamic_study.n_gen, kill
    assert opt.state_json() == reference["state"]
    # The nanny brought up a new worker process; the killed one is gone.
    client.wait_for_workers(2, timeout=60)
    assert victim not in client.run(os.getpid).values()


def test_pymoo_on_the_cluster_gives_the_in_process_f_and_g(client, small_study):
    x = np.array([[0.05, 0.06], [0.1, 0.12], [0.002, 0.002], [0.14, 0.19]])
    local = WheelDesignProblem(small_study).evaluate(x, return_as_dictionary=True)
    remote = WheelDesignProblem(small_study, client=client, chunk_size=1).evaluate(x, return_as_dictionary=True)
    assert same_bits(local["F"], remote["F"]) and same_bits(local["G"], remote["G"])


def test_python_m_rover_mdo_study_with_a_scheduler(cluster, tmp_path):
    import subprocess
    import sys

    study = tmp_path / "study.toml"
    study.write_text(
        "[optimization]\npop_size = 12\nn_gen = 3\n[sensitivity]\nenabled = false\n"
        "[scenarios]\nenabled = false\n[testbed]\nenabled = false\n"
    )
    p = subprocess.run(
        [sys.executable, "-m", "rover_mdo", "study", str(study), "--scheduler", cluster.scheduler_address,
         "--out", str(tmp_path / "out"), "--quiet"],
        capture_output=True, text=True, timeout=600,
    )
    assert p.returncode == 0, p.stderr
    assert "chosen" in p.stdout and "on 2 Dask workers" in p.stdout
    # The default study's own objectives, not the seed's two (regression: it printed the
    # tractive coefficient and the power margin whatever the study optimized).
    assert "capability" in p.stdout and "mobility mass" in p.stdout, p.stdout
    assert f"wrote {tmp_path / 'out'}" in p.stdout
    assert (tmp_path / "out" / "report.html").exists()
    import json

    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    ref = rover_mdo.Study(study).optimize()
    assert summary["chosen"]["radius_m"] == ref["chosen"]["radius_m"]
    # A missing file: the command line's message and a non-zero exit.
    p = subprocess.run([sys.executable, "-m", "rover_mdo", "study", str(tmp_path / "nope.toml")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 1 and "No such file or directory" in p.stderr


def unaligned(a):
    """A copy of `a` at an odd address, as Dask's deserialization can hand an array over."""
    a = np.ascontiguousarray(a, dtype=float)
    buf = np.zeros(a.nbytes + 1, dtype=np.uint8)
    out = np.frombuffer(buf.data, dtype=np.uint8, count=a.nbytes, offset=1).view(np.float64).reshape(a.shape)
    out[...] = a
    assert not out.flags.aligned
    return out


def test_unaligned_arrays_are_read_correctly(small_study):
    # Regression: the chunks Dask hands a worker can sit at an odd address; reading them in
    # place was undefined behaviour (a panic "The pointer must be aligned" in a debug build).
    x = np.array([[0.05, 0.06], [0.1, 0.12], [0.07, 0.09]])
    f, g = small_study.evaluate(x)
    fu, gu = small_study.evaluate(unaligned(x))
    assert same_bits(f, fu) and same_bits(g, gu)
    opt = small_study.optimizer()
    xs = opt.ask()
    f, g = small_study.evaluate(xs)
    opt.tell(unaligned(f), unaligned(g))
    w = rover_mdo.Wheel(0.06, 0.10)
    slips = np.linspace(0.1, 0.8, 8)
    a = w.equilibrium_batch(48.0, slips)
    b = w.equilibrium_batch(unaligned(np.full(8, 48.0)), unaligned(slips))
    assert same_bits(a["torque_nm"], b["torque_nm"])


def test_run_study_on_the_cluster_writes_what_the_in_process_run_writes(client, tmp_path):
    study = rover_mdo.Study({"optimization": {"pop_size": 12, "n_gen": 3}, "scenarios": {"enabled": False}})
    local = study.run(tmp_path / "local")
    seen = []
    remote = distributed.run_study(study, client, out=str(tmp_path / "remote"), chunk_size=5, callback=lambda o: seen.append(o.generation))
    drop = ("timings_s", "threads", "run_id")
    assert {k: v for k, v in remote.items() if k not in drop} == {k: v for k, v in local.items() if k not in drop}
    assert seen == [1, 2, 3]
    for name in ("population.csv", "pareto_front.csv"):
        rows = lambda d: [l for l in (d / name).read_text().splitlines() if not l.startswith("# wall")]
        assert rows(tmp_path / "remote") == rows(tmp_path / "local"), name
    assert (tmp_path / "remote" / "checkpoint.json").is_file()
