#!/usr/bin/env python3
"""Write the synthetic bevameter and shear-test files used by `rover-mdo soil fit`.

Python 3 standard library only. Run from anywhere:

    python3 data/generate_fit_data.py

The parameters are those of the presets in crates/rover-physics/src/soil/presets.rs
(copied here; the acceptance tests compare the fits with the Rust presets themselves, so a
change on one side only makes them fail). Noise: additive Gaussian, independent, with a
constant standard deviation in each file equal to NOISE_FRACTION times the largest
noise-free value of that file, drawn from random.Random(seed) with one fixed seed per file.
Only the measured quantity (pressure, shear strength, shear stress) is perturbed; sinkage,
normal stress and displacement are taken as exact. Sampling grids start where the signal
is at least five noise deviations, so no reading is negative.
"""

import math
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))
NOISE_FRACTION = 0.01
G_EARTH = 9.81  # m s^-2: bevameter and shear tests are run on Earth.

# kls1 (seed Table 1, lumped reading, docs/model.md section 2)
KLS1 = dict(keq=1.1453e6, n=0.5425, c=1999.99, phi_deg=41.55, k=0.0017)
# kls1-bevameter (Lim et al. 2021, three-plate Bekker fit)
KLS1_BEV = dict(kc=-44.06e3, kphi=3581.8e3, n=1.2594)
# lunar-nominal (Bekker/Wong) written in the Reece form. With n = 1 the two laws coincide:
# (kc/b + kphi) z = (c k'c + gamma b k'phi)(z/b) for k'c = kc/c and k'phi = kphi/gamma.
LUNAR = dict(kc=1.4e3, kphi=820e3, n=1.0, c=170.0, rho=1520.0)
LUNAR_GAMMA = LUNAR["rho"] * G_EARTH
LUNAR_REECE = dict(kc_prime=LUNAR["kc"] / LUNAR["c"], kphi_prime=LUNAR["kphi"] / LUNAR_GAMMA, n=LUNAR["n"])

PLATES_M = [0.03, 0.06, 0.10]


def noisy(rows, col, seed):
    """Add N(0, (NOISE_FRACTION * max)^2) to column `col` of every row, in place."""
    rng = random.Random(seed)
    sd = NOISE_FRACTION * max(r[col] for r in rows)
    for r in rows:
        r[col] += rng.gauss(0.0, sd)
        if r[col] < 0.0:
            raise SystemExit(f"negative reading {r}: raise the start of the grid")
    return sd


def write(name, header, rows, fmt):
    path = os.path.join(HERE, name)
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(fi.format(v) for fi, v in zip(fmt, r)) + "\n")
    return path


def main():
    notes = []
    # One plate, lumped law sigma = keq z^n: b = 0.10 m, z = 1..30 mm.
    rows = []
    for i in range(1, 31):
        z = i * 1e-3
        rows.append([0.10, z, KLS1["keq"] * z ** KLS1["n"]])
    sd = noisy(rows, 2, seed=5001)
    write("kls1_plate.csv", ["plate_width_m", "sinkage_m", "pressure_pa"], rows, ["{:.3f}", "{:.4f}", "{:.1f}"])
    notes.append(("kls1_plate.csv", len(rows), sd))

    # Three plates, Bekker law (kls1-bevameter): z = 5..40 mm.
    rows = []
    for b in PLATES_M:
        for i in range(5, 41):
            z = i * 1e-3
            rows.append([b, z, (KLS1_BEV["kc"] / b + KLS1_BEV["kphi"]) * z ** KLS1_BEV["n"]])
    sd = noisy(rows, 2, seed=5012)
    write("kls1_bevameter.csv", ["plate_width_m", "sinkage_m", "pressure_pa"], rows, ["{:.3f}", "{:.4f}", "{:.1f}"])
    notes.append(("kls1_bevameter.csv", len(rows), sd))

    # Three plates, Reece law (lunar-nominal in Reece form): z = 2..40 mm.
    rows = []
    r = LUNAR_REECE
    for b in PLATES_M:
        for i in range(2, 41):
            z = i * 1e-3
            k = LUNAR["c"] * r["kc_prime"] + LUNAR_GAMMA * b * r["kphi_prime"]
            rows.append([b, z, k * (z / b) ** r["n"]])
    sd = noisy(rows, 2, seed=5003)
    write(
        "lunar_reece_bevameter.csv", ["plate_width_m", "sinkage_m", "pressure_pa"], rows, ["{:.3f}", "{:.4f}", "{:.1f}"]
    )
    notes.append(("lunar_reece_bevameter.csv", len(rows), sd))

    # Peak shear strength (Mohr-Coulomb, kls1): sigma = 5..50 kPa.
    tan_phi = math.tan(math.radians(KLS1["phi_deg"]))
    rows = [[s * 1e3, KLS1["c"] + s * 1e3 * tan_phi] for s in range(5, 55, 5)]
    sd = noisy(rows, 1, seed=5004)
    write("kls1_shear_peak.csv", ["normal_stress_pa", "shear_strength_pa"], rows, ["{:.1f}", "{:.1f}"])
    notes.append(("kls1_shear_peak.csv", len(rows), sd))

    # Shear stress-displacement curves (Janosi-Hanamoto, kls1): sigma = 10, 20, 30, 40 kPa,
    # j = 0..30 mm every 0.5 mm, tau_max = c + sigma tan(phi).
    rows = []
    for s in (10e3, 20e3, 30e3, 40e3):
        tmax = KLS1["c"] + s * tan_phi
        for i in range(0, 61):
            j = i * 0.5e-3
            rows.append([s, j, tmax * (1.0 - math.exp(-j / KLS1["k"]))])
    # The readings at j = 0 are exactly 0 (no shear before any displacement); the noise
    # is added to the others only, so none goes negative.
    rng_rows = [r for r in rows if r[1] > 0.0]
    sd = noisy(rng_rows, 2, seed=5005)
    write(
        "kls1_shear_curve.csv",
        ["normal_stress_pa", "displacement_m", "shear_stress_pa"],
        rows,
        ["{:.1f}", "{:.5f}", "{:.1f}"],
    )
    notes.append(("kls1_shear_curve.csv", len(rows), sd))

    for name, n, sd in notes:
        print(f"{name}: {n} rows, noise standard deviation {sd:.1f} Pa")


if __name__ == "__main__":
    main()
