"""The wheel from Python: batch results against the scalar calls, broadcasting, errors."""

import math
import threading
import time

import numpy as np
import pytest

import rover_mdo

COLUMNS = [
    "slip",
    "slip_angle_deg",
    "load_n",
    "sinkage_m",
    "entry_angle_deg",
    "max_stress_angle_deg",
    "exit_angle_deg",
    "drawbar_pull_n",
    "lateral_force_n",
    "normal_force_n",
    "torque_nm",
    "moment_x_nm",
    "moment_z_nm",
    "dp_per_w",
    "iterations",
    "status",
]


def same_bits(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


def test_batch_equilibria_equal_the_scalar_calls_bit_for_bit():
    wheel = rover_mdo.Wheel(0.06, 0.10, "kls1", grousers=12, grouser_height_m=0.004, grouser_thickness_m=0.003)
    slips = np.array([-0.3, 0.0, 0.2, 0.5, 0.74, 0.9])
    loads = np.array([20.0, 48.0, 80.0])[:, None]
    angles = np.array([0.0, 10.0, -25.0])[:, None, None]
    out = wheel.equilibrium_batch(loads, slips, angles, threads=2)
    assert out["sinkage_m"].shape == (3, 3, 6)
    for k in range(3):
        for j in range(3):
            for i in range(6):
                e = wheel.equilibrium(float(loads[j, 0]), float(slips[i]), float(angles[k, 0, 0]))
                for name in COLUMNS[:-2]:
                    assert same_bits(out[name][k, j, i], getattr(e, name)), (name, k, j, i)
                assert out["iterations"][k, j, i] == e.iterations
                assert out["status"][k, j, i] == "ok"


def test_batch_over_geometries_equals_one_wheel_per_geometry():
    radius = np.array([0.045, 0.06, 0.09])
    width = np.array([0.06, 0.10, 0.11])
    out = rover_mdo.equilibrium_batch(48.0, 0.5, radius_m=radius, width_m=width, soil="kls1", gravity_m_s2=9.81)
    for i in range(3):
        e = rover_mdo.Wheel(float(radius[i]), float(width[i]), "kls1").equilibrium(48.0, 0.5)
        assert same_bits(out["sinkage_m"][i], e.sinkage_m)
        assert same_bits(out["torque_nm"][i], e.torque_nm)
    # Radii along one axis, slips along the other: a (3, 4) grid, the same per point.
    slips = np.linspace(0.1, 0.7, 4)
    grid = rover_mdo.equilibrium_batch(48.0, slips[None, :], radius_m=radius[:, None], width_m=width[:, None])
    assert grid["drawbar_pull_n"].shape == (3, 4)
    e = rover_mdo.Wheel(0.09, 0.11).equilibrium(48.0, float(slips[2]))
    assert same_bits(grid["drawbar_pull_n"][2, 2], e.drawbar_pull_n)


def test_results_do_not_depend_on_the_thread_count():
    w = rover_mdo.Wheel(0.06, 0.10)
    slips = np.linspace(-0.5, 0.9, 57)
    a = w.equilibrium_batch(48.0, slips, threads=1)
    b = w.equilibrium_batch(48.0, slips, threads=2)
    for k in COLUMNS[:-1]:
        assert same_bits(a[k], b[k]), k


def test_forces_batch_equals_the_scalar_forces():
    w = rover_mdo.Wheel(0.06, 0.10)
    h = np.array([0.001, 0.002, 0.004])
    out = w.forces_batch(h[:, None], np.array([0.1, 0.5]), 5.0)
    for i in range(3):
        for j, s in enumerate([0.1, 0.5]):
            f = w.forces(float(h[i]), s, 5.0)
            for k in ("drawbar_pull_n", "normal_force_n", "torque_nm", "lateral_force_n", "moment_z_nm"):
                assert same_bits(out[k][i, j], getattr(f, k)), k


def test_mismatched_shapes_are_refused_with_both_names_and_shapes():
    w = rover_mdo.Wheel(0.06, 0.10)
    with pytest.raises(ValueError) as e:
        w.equilibrium_batch(np.ones(3) * 48.0, np.linspace(0, 0.5, 4))
    msg = str(e.value)
    assert "slip of shape (4,)" in msg and "load_n of shape (3,)" in msg and "broadcast" in msg
    with pytest.raises(ValueError, match=r"radius_m of shape \(2,\) does not broadcast with load_n of shape \(5,\)"):
        rover_mdo.equilibrium_batch(np.full(5, 48.0), 0.5, radius_m=[0.05, 0.06], width_m=0.1)
    with pytest.raises(ValueError, match=r"width_m of shape \(2, 3\)"):
        w.equilibrium_batch(np.ones((2, 2)) * 48.0, 0.5, width_m=np.full((2, 3), 0.1))


def test_a_buried_point_is_marked_and_the_rest_solved():
    w = rover_mdo.Wheel(0.06, 0.10)
    out = w.equilibrium_batch([48.0, 4800.0, 30.0], 0.5)
    assert list(out["status"]) == ["ok", "buried", "ok"]
    assert math.isnan(out["sinkage_m"][1]) and out["iterations"][1] == 0
    assert out["sinkage_m"][0] > 0 and out["sinkage_m"][2] > 0


def test_a_batch_is_a_pandas_table_as_it_is():
    pd = pytest.importorskip("pandas")
    w = rover_mdo.Wheel(0.06, 0.10)
    df = pd.DataFrame(w.equilibrium_batch(48.0, np.linspace(0, 0.9, 10)))
    assert len(df) == 10
    assert set(COLUMNS) <= set(df.columns)
    assert df["dp_per_w"].is_monotonic_increasing


def test_the_gil_is_released_during_a_batch():
    w = rover_mdo.Wheel(0.06, 0.10, grousers=16, grouser_height_m=0.005, grouser_thickness_m=0.003)
    slips = np.tile(np.linspace(0.05, 0.9, 50), 400)
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t0 = time.perf_counter()
    t.start()
    w.equilibrium_batch(48.0, slips, threads=1)
    t1 = time.perf_counter()
    done.set()
    t.join()
    # The Python thread ran while Rust worked: it ticked during the call.
    during = [x for x in ticks if t0 < x < t1]
    assert t1 - t0 > 0.02
    assert len(during) >= 5, (len(during), t1 - t0)


def cli_message(cli, *args):
    code, _, err = cli(*args)
    assert code != 0
    line = err.strip().splitlines()[-1]
    assert line.startswith("error: ")
    return line[len("error: ") :]


def test_bad_arguments_raise_with_the_command_line_message(cli, tmp_path):
    # Negative radius: ValueError, the CLI's line exactly.
    with pytest.raises(ValueError) as e:
        rover_mdo.Wheel(-0.1, 0.1)
    assert str(e.value) == cli_message(cli, "wheel", "--wheel-radius-m", "-0.1", "--wheel-width-m", "0.1", "--load-n", "48", "--slip", "0.5")
    # NaN slip: the CLI refuses it where it reads the value (from a wheel file here), with
    # the model's message.
    f = tmp_path / "w.toml"
    f.write_text("radius_m = 0.06\nwidth_m = 0.1\nload_n = 48.0\nslip = nan\n")
    with pytest.raises(ValueError) as e:
        rover_mdo.Wheel(0.06, 0.1).equilibrium(48.0, float("nan"))
    assert str(e.value) == cli_message(cli, "wheel", "--wheel-file", f)
    assert "slip = NaN is out of range: valid range is [-1, 1]" in str(e.value)
    # A buried wheel: BuriedError (a ValueError), the CLI's line.
    with pytest.raises(rover_mdo.BuriedError) as e:
        rover_mdo.Wheel(0.06, 0.1).equilibrium(4800.0, 0.5)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == cli_message(cli, "wheel", "--wheel-radius-m", "0.06", "--wheel-width-m", "0.1", "--load-n", "4800", "--slip", "0.5")
    # A missing soil file: FileNotFoundError, the CLI's message after its flag name.
    missing = tmp_path / "nope.toml"
    with pytest.raises(FileNotFoundError) as e:
        rover_mdo.Soil.from_file(missing)
    assert cli_message(cli, "wheel", "--soil-file", missing, "--wheel-radius-m", "0.06", "--wheel-width-m", "0.1", "--load-n", "48", "--slip", "0.5") == f"--soil-file: {e.value}"
    # A missing study file.
    with pytest.raises(FileNotFoundError) as e:
        rover_mdo.Study(missing)
    assert str(e.value) == cli_message(cli, "study", missing)
    # An unknown soil name.
    with pytest.raises(ValueError) as e:
        rover_mdo.Wheel(0.06, 0.1, "moon-dust")
    assert f"--soil: {e.value}" == cli_message(cli, "wheel", "--soil", "moon-dust", "--wheel-radius-m", "0.06", "--wheel-width-m", "0.1", "--load-n", "48", "--slip", "0.5")


def test_batch_errors_name_the_first_bad_point():
    w = rover_mdo.Wheel(0.06, 0.10)
    with pytest.raises(ValueError, match=r"at index 2: slip = NaN is out of range: valid range is \[-1, 1\]"):
        w.equilibrium_batch(48.0, [0.1, 0.2, float("nan")])
    with pytest.raises(ValueError, match=r"at index 1: load_n = -5 is out of range"):
        w.equilibrium_batch([48.0, -5.0], 0.2)
    with pytest.raises(ValueError, match=r"at index 1: wheel: radius_m = -0.06 is out of range: valid range is \(0, inf\)"):
        rover_mdo.equilibrium_batch(48.0, 0.2, radius_m=[0.06, -0.06], width_m=0.1)
    with pytest.raises(ValueError, match=r"slip_angle_deg = 95 is out of range: valid range is \(-90, 90\)"):
        w.equilibrium(48.0, 0.2, 95.0)


def test_soils_validate_their_fields_and_round_trip():
    s = rover_mdo.Soil.preset("kls1")
    assert s.name == "kls1" and s.law == "lumped"
    back = rover_mdo.Soil.from_toml(s.to_toml())
    assert back.n == s.n and back.friction_angle_deg == pytest.approx(s.friction_angle_deg, rel=1e-14)
    d = s.to_dict()
    made = rover_mdo.Soil(**d)
    assert made.n == s.n and made.cohesion_pa == s.cohesion_pa
    with pytest.raises(ValueError, match=r"friction_angle_deg = 95 is out of range: valid range is \(0, 90\)"):
        rover_mdo.Soil(**{**d, "friction_angle_deg": 95.0})
    with pytest.raises(ValueError, match="needs kc"):
        rover_mdo.Soil(name="x", law="bekker", n=1.0, cohesion_pa=0.0, friction_angle_deg=30.0,
                       shear_modulus_x_m=0.01, bulk_density_kg_m3=1600.0, kphi=1e6)
    assert "kls1" in rover_mdo.soil_presets()


def test_wheels_and_soils_pickle():
    import pickle

    w = rover_mdo.Wheel(0.06, 0.10, "jsc-1a", contact=rover_mdo.Contact(a0=0.43, a1=0.32, nodes=12))
    w2 = pickle.loads(pickle.dumps(w))
    assert same_bits(w.equilibrium(48.0, 0.4).torque_nm, w2.equilibrium(48.0, 0.4).torque_nm)
    assert w2.contact.nodes == 12 and w2.soil.name == "jsc-1a"
