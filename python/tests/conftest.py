"""Shared fixtures: the command line's binary, a 2-worker Dask LocalCluster, small studies."""

import os
import pathlib
import shutil
import subprocess

import pytest

import rover_mdo

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _binary():
    env = os.environ.get("ROVER_MDO_BIN")
    if env:
        return env
    for p in (ROOT / "target" / "debug" / "rover-mdo", ROOT / "target" / "release" / "rover-mdo"):
        if p.exists():
            return str(p)
    return shutil.which("rover-mdo")


@pytest.fixture(scope="session")
def cli():
    """Run the rover-mdo binary; returns (exit code, stdout, stderr)."""
    exe = _binary()
    if exe is None:
        pytest.skip("the rover-mdo binary is not built (scripts/test builds it and sets ROVER_MDO_BIN)")

    def run(*args, cwd=None):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=600)
        return p.returncode, p.stdout, p.stderr

    return run


@pytest.fixture(scope="session")
def cluster():
    """A LocalCluster of 2 worker processes, one thread each."""
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        yield c


@pytest.fixture()
def client(cluster):
    from dask.distributed import Client

    with Client(cluster) as c:
        c.wait_for_workers(2, timeout=60)
        yield c


SMALL = {
    "study": {"formulation": "seed"},
    "optimization": {"pop_size": 16, "n_gen": 5},
    "sensitivity": {"enabled": False},
    "scenarios": {"enabled": False},
    "testbed": {"enabled": False},
}


@pytest.fixture(scope="session")
def small_study():
    """The default study, 16 x 5, quasi-static, without its other stages."""
    return rover_mdo.Study(SMALL)


@pytest.fixture(scope="session")
def dynamic_study():
    """The default study at dynamic fidelity (4 s drives), 12 x 4."""
    d = {k: dict(v) for k, v in SMALL.items()}
    d["optimization"].update(pop_size=12, n_gen=4, fidelity="dynamic", dynamic_duration_s=4.0, dynamic_dt_s=0.05)
    return rover_mdo.Study(d)
