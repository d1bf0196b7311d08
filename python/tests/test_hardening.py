"""Python fails as Python: a batch over the budget, a runaway thread count, arrays that would be
cast wrongly, non-finite objectives and a bad study dict raise an exception before any work,
and the interpreter lives on. And Study.run never follows a symlinked lock file."""

import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import rover_mdo


def test_regression_6_a_batch_over_the_budget_raises_memory_error_and_the_interpreter_lives_on():
    # This aborted the interpreter with "memory allocation of 8000000000000 bytes failed".
    code = (
        "import numpy as np, rover_mdo\n"
        "w = rover_mdo.Wheel(0.06, 0.10)\n"
        "try:\n"
        "    w.equilibrium_batch(np.full((10**6, 1), 48.0), np.linspace(0, 0.9, 10**6))\n"
        "except MemoryError as e:\n"
        "    print('raised', e)\n"
        "print('alive')\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "raised" in p.stdout and "1e12" in p.stdout and "bytes" in p.stdout, p.stdout
    assert p.stdout.strip().endswith("alive")
    w = rover_mdo.Wheel(0.06, 0.10)
    with pytest.raises(MemoryError, match="budget"):
        w.equilibrium_batch(np.full((10**6, 1), 48.0), np.linspace(0, 0.9, 10**6))
    assert w.equilibrium_batch([48.0], [0.5])["sinkage_m"].shape == (1,)


def test_regression_6_threads_are_capped_as_on_the_command_line():
    w = rover_mdo.Wheel(0.06, 0.10)
    with pytest.raises(ValueError, match=r"threads = 1000000 is out of range: valid range is \[1, "):
        w.equilibrium_batch([48.0], [0.5], threads=10**6)
    with pytest.raises(ValueError, match="threads = 0"):
        w.equilibrium_batch([48.0], [0.5], threads=0)


@pytest.mark.parametrize(
    "value, what",
    [
        (np.array([48.0 + 1j]), "complex"),
        (np.array(["2026-01-01"], dtype="datetime64[D]"), "dates"),
        (np.array([1], dtype="timedelta64[s]"), "durations"),
        (np.array([48.0], dtype=object), "Python objects"),
        (np.ma.masked_array([48.0, 50.0], mask=[False, True]), "masked array"),
        (48.0 + 0j, "complex"),
    ],
)
def test_regression_6_arrays_that_would_be_cast_wrongly_raise_type_error(value, what):
    w = rover_mdo.Wheel(0.06, 0.10)
    with pytest.raises(TypeError, match=f"load_n: .*{what}"):
        w.equilibrium_batch(value, 0.5)


def test_regression_6_tell_refuses_non_finite_objectives(small_study):
    opt = small_study.optimizer()
    x = opt.ask()
    f, g = small_study.evaluate(x)
    for bad in (np.nan, np.inf):
        f2 = np.array(f, dtype=float)
        f2[3, 1] = bad
        with pytest.raises(ValueError, match=r"F\[3, 1\] = .*must be finite"):
            opt.tell(f2, g)
    opt.tell(f, g)  # the ask is still open: the refused tell changed nothing
    assert opt.generation == 1


def test_regression_6_a_bad_study_dict_names_its_key_path():
    with pytest.raises(ValueError, match=r"optimization\.pop_size: NaN is not a finite number"):
        rover_mdo.Study({"optimization": {"pop_size": float("nan")}})
    with pytest.raises(ValueError, match=r"states\[1\]\.slope_deg: inf"):
        rover_mdo.Study({"states": [{"name": "a", "slope_deg": 0.0}, {"name": "b", "slope_deg": float("inf")}]})
    with pytest.raises(TypeError, match=r"seed: a complex"):
        rover_mdo.Study({"seed": 1j})


@pytest.mark.skipif(os.name != "posix", reason="symbolic links")
def test_regression_2_study_run_never_follows_a_symlinked_lock_file(tmp_path):
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "lock.txt").write_text("keep me")
    before = (victim / "lock.txt").stat().st_mtime_ns
    out = tmp_path / "o2"
    out.mkdir()
    (out / ".rover-mdo.lock").symlink_to(victim / "lock.txt")
    study = rover_mdo.Study({"sensitivity": {"enabled": False}, "scenarios": {"enabled": False}}, quick=True)
    with pytest.raises(ValueError, match="is a symbolic link"):
        study.run(str(out))
    assert (victim / "lock.txt").read_text() == "keep me"
    assert (victim / "lock.txt").stat().st_mtime_ns == before
    assert sorted(p.name for p in out.iterdir()) == [".rover-mdo.lock"]
