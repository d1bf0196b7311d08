//! Named soil presets, each with its source (docs/model.md §2 table).

use super::{PressureSinkage, Soil, SoilParams};

/// Names accepted by [`preset`].
pub const PRESET_NAMES: &[&str] = &[
    "kls1",
    "kls1-bevameter",
    "lunar-nominal",
    "jsc-1a",
    "fjs-1",
    "grc-1",
    "dry-sand",
    "ishigami-simulant",
];

/// Janosi–Hanamoto K assumed where a source gives none: 18 mm, the lunar-nominal value of
/// Bekker/Wong, typical of lunar soils and their simulants.
const TYPICAL_LUNAR_K_M: f64 = 0.018;
/// Bulk density assumed where a source gives none: 1600 kg m⁻³, the density at which the
/// KLS-1 and Ishigami simulant tests were run and mid-range of lunar simulant beds
/// (1500–1800 kg m⁻³).
const TYPICAL_DENSITY_KG_M3: f64 = 1600.0;

fn deg(v: f64) -> f64 {
    v.to_radians()
}

/// Bekker soil from the units of the docs/model.md §2.3 table: kc in kN m^-(n+1), kφ in kN m^-(n+2),
/// c in kPa, φ in degrees, K in m.
#[allow(clippy::too_many_arguments)]
fn bekker(
    name: &str,
    source: &str,
    n: f64,
    kc_kn: f64,
    kphi_kn: f64,
    c_kpa: f64,
    phi_deg: f64,
    k_m: f64,
    rho: f64,
    test_gravity_m_s2: Option<f64>,
) -> SoilParams {
    SoilParams {
        name: name.into(),
        source: source.into(),
        pressure_sinkage: PressureSinkage::Bekker {
            kc: kc_kn * 1e3,
            kphi: kphi_kn * 1e3,
            n,
        },
        cohesion_pa: c_kpa * 1e3,
        friction_angle_rad: deg(phi_deg),
        shear_modulus_x_m: k_m,
        shear_modulus_y_m: k_m,
        bulk_density_kg_m3: rho,
        test_gravity_m_s2,
    }
}

/// Gravity of a laboratory on Earth \[m s⁻²\], for soils measured there.
///
/// Test gravity of the presets: 9.81 m s⁻² where the source is a laboratory test on Earth
/// (KLS-1, Wong's dry sand, Ishigami's simulant), so that a Bekker kφ scales with gravity
/// where the soil is used elsewhere (`Soil::pressure_sinkage_at`). None for lunar-nominal,
/// whose parameters were set for the lunar surface itself, and for the literature
/// compilations (JSC-1A, FJS-1, GRC-1), which do not state the conditions of the tests
/// behind them: their parameters are used as they stand. None also for the KLS-1
/// bevameter fit, though measured on Earth: its kc is negative, a least-squares artefact
/// (docs/soil.md) that no longer stands for the cohesive term, and scaling kφ alone would
/// make kc/b + kφ negative for wheels under 0.07 m wide at lunar gravity.
const EARTH_G: f64 = 9.81;

/// The preset of that name, validated; `None` for an unknown name. Names are
/// case-insensitive (`KLS1` is `kls1`), here and so wherever a soil is looked up by name:
/// every command's `--soil`, the study file's `[soil] preset`, Python's `Soil.preset`.
pub fn preset(name: &str) -> Option<Soil> {
    let p = match name.to_ascii_lowercase().as_str() {
        // KLS-1 as the seed's Table 1 gives it: γd = 1.756 t m⁻³, n = 0.5425,
        // keq = 1.1453 "kN/m^n", c = 1999.99 Pa, φ = 41.55°, K = 0.0017 m.
        //
        // Reading of keq (docs/model.md §2): taken literally, keq = 1145.3 — in the lumped
        // reading σ = keq z^n or in the seed's eq. 5 reading σ = keq (z/b)^n — gives no
        // load equilibrium for the 0.06 m × 0.10 m wheel at 48 N: it sinks past its radius.
        // The unit "m^n" points to the lumped law σ = keq z^n, and reading the prefix as
        // M rather than k gives keq = 1.1453e6 N m^-(n+2). That predicts 2–2.6 mm of
        // sinkage at 48 N and slip 0.2, the order of the 3.5 mm measured at slip 0.5
        // (seed §5.2.2). Alternatives kept out of the preset: keq = 1145.3 (buries every
        // testbed wheel); the Reece reading keq (z/b)^n with keq = 1.1453e6 (gives
        // σ ~ b^-n times larger pressures, sinkage well under 1 mm).
        "kls1" => SoilParams {
            name: "kls1".into(),
            source: "Kim & Yu, Energies 13:6652 (2020), Table 1; keq read as 1.1453 MN m^-(n+2) in the lumped law (docs/model.md §2)".into(),
            pressure_sinkage: PressureSinkage::Lumped { keq: 1.1453e6, n: 0.5425 },
            cohesion_pa: 1999.99,
            friction_angle_rad: deg(41.55),
            shear_modulus_x_m: 0.0017,
            shear_modulus_y_m: 0.0017,
            bulk_density_kg_m3: 1756.0,
            // Measured on Earth (seed §2.2). The lumped law cannot be scaled to another
            // gravity, so this changes no number; it records where keq holds.
            test_gravity_m_s2: Some(EARTH_G),
        },
        "kls1-bevameter" => bekker(
            "kls1-bevameter",
            "Lim et al., J. Astron. Space Sci. 38(4):237 (2021), three-plate bevameter fit; c and φ from Wang & Han, J. Korean Geotech. Soc. 32(11) (2016); K from the seed's Table 1 (1.7 mm)",
            1.2594,
            -44.06,
            3581.8,
            1.716,
            40.6,
            0.0017,
            1600.0,
            None,
        ),
        "lunar-nominal" => bekker(
            "lunar-nominal",
            "Bekker; Wong, Theory of Ground Vehicles (LRV-era lunar soil model)",
            1.0,
            1.4,
            820.0,
            0.17,
            35.0,
            0.018,
            1520.0,
            None,
        ),
        "jsc-1a" => bekker(
            "jsc-1a",
            "literature compilations of JSC-1A terramechanics parameters; K = 18 mm and ρ = 1600 kg/m³ assumed (typical lunar values, not given)",
            1.0,
            1.4,
            820.0,
            1.0,
            45.0,
            TYPICAL_LUNAR_K_M,
            TYPICAL_DENSITY_KG_M3,
            None,
        ),
        "fjs-1" => bekker(
            "fjs-1",
            "literature compilations of FJS-1 terramechanics parameters; K = 18 mm and ρ = 1600 kg/m³ assumed (typical lunar values, not given)",
            1.0,
            1.37,
            820.0,
            0.2,
            38.0,
            TYPICAL_LUNAR_K_M,
            TYPICAL_DENSITY_KG_M3,
            None,
        ),
        "grc-1" => bekker(
            "grc-1",
            "literature compilations of GRC-1 terramechanics parameters (Oravec et al., J. Terramech. 47:361, 2010); K = 18 mm and ρ = 1600 kg/m³ assumed (typical lunar values, not given)",
            0.8,
            0.7,
            505.0,
            0.25,
            38.0,
            TYPICAL_LUNAR_K_M,
            TYPICAL_DENSITY_KG_M3,
            None,
        ),
        "dry-sand" => bekker(
            "dry-sand",
            "Wong, Theory of Ground Vehicles, dry sand (LLL); K = 25 mm (Wong's typical value for dry sand) and ρ = 1600 kg/m³ assumed",
            1.1,
            0.99,
            1528.43,
            1.04,
            28.0,
            0.025,
            TYPICAL_DENSITY_KG_M3,
            Some(EARTH_G),
        ),
        "ishigami-simulant" => bekker(
            "ishigami-simulant",
            "Ishigami et al., J. Field Robotics 24(3):233 (2007), lunar regolith simulant; K = 18 mm assumed (typical lunar value)",
            1.0,
            1.37,
            814.0,
            0.8,
            37.2,
            TYPICAL_LUNAR_K_M,
            1600.0,
            Some(EARTH_G),
        ),
        _ => return None,
    };
    Some(Soil::new(p).expect("presets are valid"))
}
