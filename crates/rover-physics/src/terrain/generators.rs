//! Synthetic terrains: flat ground, planes, seeded crater fields and rock fields.
//!
//! Random terrains draw from one ChaCha8 stream seeded by the caller, so one seed fixes the
//! terrain on every machine and thread count.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::grid::{GridSpec, HeightMap};
use crate::error::{PhysicsError, Range, Result, check, positive};

/// Most craters or rocks one call places; more is an input mistake (a density meant per km²
/// given per m², a minimum diameter far below the grid spacing).
pub const MAX_FEATURES: usize = 2_000_000;

/// Flat ground at height `height_m` \[m\].
pub fn flat(grid: GridSpec, height_m: f64) -> Result<HeightMap> {
    check("height_m", height_m, Range::Open(f64::NEG_INFINITY, f64::INFINITY))?;
    HeightMap::from_fn(grid, |_, _| height_m)
}

fn slope(field: &str, v: f64) -> Result<f64> {
    // 80° keeps tan θ below 6, far past any drivable slope; beyond it a plane is a wall.
    let max = 80f64.to_radians();
    Ok(check(field, v, Range::Closed(-max, max))?.tan())
}

/// The plane `z = x tan θx + y tan θy` \[m\] through the origin: θx is the slope along x
/// (positive: uphill towards +x), θy across it (positive: rising towards +y). Both in
/// [−80°, 80°], in radians.
pub fn plane(grid: GridSpec, slope_x_rad: f64, slope_y_rad: f64) -> Result<HeightMap> {
    let (gx, gy) = (slope("slope_x_rad", slope_x_rad)?, slope("slope_y_rad", slope_y_rad)?);
    HeightMap::from_fn(grid, |x, y| gx * x + gy * y)
}

/// An inclined plane for climbing or descending along +x: `z = x tan θ` (θ > 0 uphill,
/// θ < 0 downhill), θ in [−80°, 80°] in radians. The seed's climbing scenario is θ = 2.2°.
pub fn inclined(grid: GridSpec, slope_rad: f64) -> Result<HeightMap> {
    plane(grid, slope_rad, 0.0)
}

/// A side slope for a traverse along +x: `z = y tan θ`, the ground rising to the left (+y)
/// of a rover heading +x for θ > 0. θ in [−80°, 80°] in radians. The seed's side-slope
/// scenario is θ = 2.2°.
pub fn side_slope(grid: GridSpec, slope_rad: f64) -> Result<HeightMap> {
    plane(grid, 0.0, slope_rad)
}

/// One simple (bowl-shaped) crater.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crater {
    /// Centre x \[m\].
    pub x_m: f64,
    /// Centre y \[m\].
    pub y_m: f64,
    /// Rim-crest diameter D \[m\].
    pub diameter_m: f64,
    /// Depth d from rim crest to floor \[m\].
    pub depth_m: f64,
    /// Rim height h above the surrounding ground \[m\].
    pub rim_height_m: f64,
}

/// Ejecta blanket ends at this many crater radii.
const EJECTA_EXTENT: f64 = 3.0;

impl Crater {
    /// Height change at distance `r_m` from the centre \[m\]. With `ρ = r / (D/2)`:
    ///
    /// - bowl, `ρ ≤ 1`: `Δz = h − d (1 − ρ²)` — a paraboloid from the floor at `h − d` to the
    ///   rim crest at `h` (fresh simple craters are close to paraboloids; Pike 1977);
    /// - ejecta, `1 < ρ ≤ 3`: `Δz = h (ρ⁻³ − 3⁻³) / (1 − 3⁻³)` — the ρ⁻³ thinning of ejecta
    ///   of McGetchin, Settle & Head (1973, EPSL 20, 226, eq. 1), shifted to reach zero at
    ///   three radii so that the field is continuous;
    /// - `ρ > 3`: 0.
    ///
    /// Continuous everywhere (Δz = h at the rim on both sides).
    pub fn profile_m(&self, r_m: f64) -> f64 {
        let rho = r_m / (0.5 * self.diameter_m);
        if rho <= 1.0 {
            self.rim_height_m - self.depth_m * (1.0 - rho * rho)
        } else if rho <= EJECTA_EXTENT {
            let tail = EJECTA_EXTENT.powi(-3);
            self.rim_height_m * (rho.powi(-3) - tail) / (1.0 - tail)
        } else {
            0.0
        }
    }

    /// Radius of influence (end of the ejecta blanket) \[m\].
    pub fn extent_m(&self) -> f64 {
        EJECTA_EXTENT * 0.5 * self.diameter_m
    }
}

/// Parameters of a seeded crater field.
///
/// Diameters follow the cumulative power law `N(≥D) = K (D / 1 m)^(−b)` craters per m²,
/// truncated to `[D_min, D_max]`. For small lunar craters (D below ~100 m) the surface is in
/// the equilibrium (saturation) state with `b ≈ 2` and `K ≈ 10^−1.1 ≈ 0.079` m⁻² (Trask 1966,
/// Ranger VIII–IX reports, JPL TR 32-800: log N = 10.9 − 2 log D per 10⁶ km², D in m;
/// Shoemaker 1965 gives the same slope). A younger surface has a fraction of that density.
///
/// Each crater's depth/diameter ratio is drawn uniformly from `depth_ratio`: 0.2 for fresh
/// simple craters (Pike 1977, "Size-dependence in the shape of fresh impact craters on the
/// Moon": d = 0.196 D^1.010 below 15 km), lower as they degrade (≈ 0.1 for the
/// subdued small craters that dominate an equilibrium population). The rim height is
/// `rim_ratio · d`: 0.18 from Pike's fresh-crater rim height 0.036 D^1.014 over his depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CraterField {
    /// K: craters per m² with D ≥ 1 m.
    pub density_per_m2: f64,
    /// b: cumulative power-law exponent, in (0, 6].
    pub exponent: f64,
    /// Smallest crater diameter \[m\].
    pub min_diameter_m: f64,
    /// Largest crater diameter \[m\].
    pub max_diameter_m: f64,
    /// Range of depth/diameter ratios, within (0, 0.5].
    pub depth_ratio: (f64, f64),
    /// Rim height over depth, in [0, 1].
    pub rim_ratio: f64,
    /// Seed of the ChaCha8 stream.
    pub seed: u64,
}

/// K of the lunar small-crater equilibrium, craters per m² with D ≥ 1 m (Trask 1966).
pub const LUNAR_EQUILIBRIUM_DENSITY_PER_M2: f64 = 0.079_432_823_472_428_15; // 10^-1.1

impl CraterField {
    /// A lunar field at `fraction` of the small-crater equilibrium density (1: a saturated
    /// old mare surface), `b = 2`, d/D in [0.1, 0.2], rim ratio 0.18, diameters in
    /// `[min_diameter_m, max_diameter_m]`.
    pub fn lunar(fraction: f64, min_diameter_m: f64, max_diameter_m: f64, seed: u64) -> Result<Self> {
        check("fraction", fraction, Range::OpenClosed(0.0, 1.0))?;
        let f = Self {
            density_per_m2: fraction * LUNAR_EQUILIBRIUM_DENSITY_PER_M2,
            exponent: 2.0,
            min_diameter_m,
            max_diameter_m,
            depth_ratio: (0.1, 0.2),
            rim_ratio: 0.18,
            seed,
        };
        f.validate()?;
        Ok(f)
    }

    /// Check every parameter.
    pub fn validate(&self) -> Result<()> {
        positive("density_per_m2", self.density_per_m2)?;
        check("exponent", self.exponent, Range::OpenClosed(0.0, 6.0))?;
        positive("min_diameter_m", self.min_diameter_m)?;
        check(
            "max_diameter_m",
            self.max_diameter_m,
            Range::Open(self.min_diameter_m, f64::INFINITY),
        )?;
        check("depth_ratio.0", self.depth_ratio.0, Range::OpenClosed(0.0, 0.5))?;
        check(
            "depth_ratio.1",
            self.depth_ratio.1,
            Range::Closed(self.depth_ratio.0, 0.5),
        )?;
        check("rim_ratio", self.rim_ratio, Range::Closed(0.0, 1.0))?;
        Ok(())
    }

    /// Expected craters per m² with D in `[D_min, D_max]`: `K (D_min^−b − D_max^−b)`.
    pub fn craters_per_m2(&self) -> f64 {
        self.density_per_m2 * (self.min_diameter_m.powf(-self.exponent) - self.max_diameter_m.powf(-self.exponent))
    }

    /// The craters of this field over `grid`: centres uniform over the map widened by the
    /// largest crater's ejecta radius on every side (so craters just off the map still
    /// reach onto it), their number the expected count over that area rounded to the
    /// nearest integer, diameters by inverting the truncated power law,
    /// `D = (D_min^−b − u (D_min^−b − D_max^−b))^(−1/b)`, u uniform in [0, 1).
    /// Draws per crater, in order: u, x, y, depth ratio.
    pub fn sample(&self, grid: &GridSpec) -> Result<Vec<Crater>> {
        self.validate()?;
        let pad = EJECTA_EXTENT * 0.5 * self.max_diameter_m;
        let ((x0, x1), (y0, y1)) = padded_extent(grid, pad);
        let n = feature_count(
            "crater",
            self.craters_per_m2() * (x1 - x0) * (y1 - y0),
            "raise min_diameter_m or lower density_per_m2",
        )?;
        let (a, b) = (
            self.min_diameter_m.powf(-self.exponent),
            self.max_diameter_m.powf(-self.exponent),
        );
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            let u: f64 = rng.random();
            let diameter_m = (a - u * (a - b))
                .powf(-1.0 / self.exponent)
                .clamp(self.min_diameter_m, self.max_diameter_m);
            let x_m = x0 + rng.random::<f64>() * (x1 - x0);
            let y_m = y0 + rng.random::<f64>() * (y1 - y0);
            let ratio = self.depth_ratio.0 + rng.random::<f64>() * (self.depth_ratio.1 - self.depth_ratio.0);
            let depth_m = ratio * diameter_m;
            out.push(Crater {
                x_m,
                y_m,
                diameter_m,
                depth_m,
                rim_height_m: self.rim_ratio * depth_m,
            });
        }
        Ok(out)
    }
}

/// The grid's extent widened by `pad` \[m\] on every side, ((x0, x1), (y0, y1)) \[m\]: features
/// centred just off the map still reach onto it.
fn padded_extent(grid: &GridSpec, pad_m: f64) -> ((f64, f64), (f64, f64)) {
    (
        (grid.x0_m() - pad_m, grid.x_max_m() + pad_m),
        (grid.y0_m() - pad_m, grid.y_max_m() + pad_m),
    )
}

/// The number of `kind`s to place, `expected` rounded; an error with `advice` when that is
/// not a number or reaches [`MAX_FEATURES`].
fn feature_count(kind: &str, expected: f64, advice: &str) -> Result<usize> {
    if expected.is_nan() || expected >= MAX_FEATURES as f64 {
        return Err(PhysicsError::Inconsistent {
            field: format!("{kind} field"),
            reason: format!("{expected:.0} {kind}s expected on the map, more than {MAX_FEATURES}: {advice}"),
        });
    }
    Ok(expected.round() as usize)
}

/// Add craters to a map: each crater's [`Crater::profile_m`] is added to the node heights
/// within its extent (superposition, in the order given).
pub fn add_craters(map: &mut HeightMap, craters: &[Crater]) {
    for c in craters {
        let e = c.extent_m();
        map.add_fn((c.x_m - e, c.x_m + e), (c.y_m - e, c.y_m + e), |x, y| {
            c.profile_m((x - c.x_m).hypot(y - c.y_m))
        });
    }
}

/// One rock, a half-ellipsoid standing on the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rock {
    /// Centre x \[m\].
    pub x_m: f64,
    /// Centre y \[m\].
    pub y_m: f64,
    /// Diameter D of the footprint \[m\].
    pub diameter_m: f64,
    /// Height H above the ground \[m\].
    pub height_m: f64,
}

impl Rock {
    /// Height added at distance `r_m` from the centre: `H √(1 − (2r/D)²)` inside the
    /// footprint, 0 outside \[m\].
    pub fn profile_m(&self, r_m: f64) -> f64 {
        let rho = 2.0 * r_m / self.diameter_m;
        if rho < 1.0 {
            self.height_m * (1.0 - rho * rho).sqrt()
        } else {
            0.0
        }
    }
}

/// Parameters of a seeded rock field after Golombek & Rapp (1997, JGR 102(E2), 4117,
/// eqs. 2–3): the cumulative fraction of the area covered by rocks of diameter ≥ D is
/// `F(D) = k exp(−q D)` with `q = 1.79 + 0.152 / k` [1/m], `k` the total rock abundance
/// (fraction of area covered by rocks). Mars landing sites have k ≈ 0.02–0.2 (Golombek &
/// Rapp 1997); the lunar maria have well under 0.01 (Bandfield et al. 2011, JGR 116,
/// E00H02, Diviner rock abundance). The number density follows as
/// `n(D) = −F'(D) / (π D² / 4) = (4 k q / π) e^(−qD) / D²` per m² per m. Rocks stand
/// `height_ratio · D` high; about 0.5 (Golombek et al. 2003, JGR 108(E12), 8086).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RockField {
    /// k: total fraction of the area covered by rocks, in (0, 0.5].
    pub abundance: f64,
    /// Smallest rock diameter placed \[m\].
    pub min_diameter_m: f64,
    /// Largest rock diameter placed \[m\].
    pub max_diameter_m: f64,
    /// Rock height over diameter, in (0, 1].
    pub height_ratio: f64,
    /// Seed of the ChaCha8 stream.
    pub seed: u64,
}

/// Intervals of the tabulated cumulative distribution of rock diameters (in ln D).
const ROCK_TABLE: usize = 2048;

impl RockField {
    /// Check every parameter.
    pub fn validate(&self) -> Result<()> {
        check("abundance", self.abundance, Range::OpenClosed(0.0, 0.5))?;
        positive("min_diameter_m", self.min_diameter_m)?;
        check(
            "max_diameter_m",
            self.max_diameter_m,
            Range::Open(self.min_diameter_m, f64::INFINITY),
        )?;
        check("height_ratio", self.height_ratio, Range::OpenClosed(0.0, 1.0))?;
        Ok(())
    }

    /// q(k) = 1.79 + 0.152 / k [1/m] (Golombek & Rapp 1997, eq. 3).
    pub fn decay_per_m(&self) -> f64 {
        1.79 + 0.152 / self.abundance
    }

    /// Cumulative table over s = ln D of the number density per m²: `(s, N(D_min..e^s))`,
    /// trapezoidal on `n(D) D ds`.
    fn table(&self) -> Vec<(f64, f64)> {
        let q = self.decay_per_m();
        let c = 4.0 * self.abundance * q / std::f64::consts::PI;
        let (s0, s1) = (self.min_diameter_m.ln(), self.max_diameter_m.ln());
        let g = |s: f64| {
            let d = s.exp();
            c * (-q * d).exp() / d
        };
        let h = (s1 - s0) / ROCK_TABLE as f64;
        let mut out = Vec::with_capacity(ROCK_TABLE + 1);
        let mut acc = 0.0;
        out.push((s0, 0.0));
        for k in 1..=ROCK_TABLE {
            let (a, b) = (s0 + (k - 1) as f64 * h, s0 + k as f64 * h);
            acc += 0.5 * h * (g(a) + g(b));
            out.push((b, acc));
        }
        out
    }

    /// Expected rocks per m² with D in `[D_min, D_max]`: `∫ n(D) dD`.
    pub fn rocks_per_m2(&self) -> f64 {
        self.table().last().map_or(0.0, |t| t.1)
    }

    /// Fraction of the area covered by the rocks in `[D_min, D_max]`:
    /// `F(D_min) − F(D_max) = k (e^(−q D_min) − e^(−q D_max))`.
    pub fn covered_fraction(&self) -> f64 {
        let q = self.decay_per_m();
        self.abundance * ((-q * self.min_diameter_m).exp() - (-q * self.max_diameter_m).exp())
    }

    /// The rocks of this field over `grid`: centres uniform over the map widened by the
    /// largest rock's radius, their number the expected count rounded, diameters by
    /// inverting the tabulated cumulative distribution (linear within a table interval).
    /// Draws per rock, in order: u, x, y.
    pub fn sample(&self, grid: &GridSpec) -> Result<Vec<Rock>> {
        self.validate()?;
        let table = self.table();
        let total = table[ROCK_TABLE].1;
        let pad = 0.5 * self.max_diameter_m;
        let ((x0, x1), (y0, y1)) = padded_extent(grid, pad);
        let n = feature_count("rock", total * (x1 - x0) * (y1 - y0), "raise min_diameter_m")?;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            let target = rng.random::<f64>() * total;
            let k = table.partition_point(|t| t.1 < target).clamp(1, ROCK_TABLE);
            let ((sa, na), (sb, nb)) = (table[k - 1], table[k]);
            let s = if nb > na {
                sa + (target - na) / (nb - na) * (sb - sa)
            } else {
                sa
            };
            let diameter_m = s.exp().clamp(self.min_diameter_m, self.max_diameter_m);
            let x_m = x0 + rng.random::<f64>() * (x1 - x0);
            let y_m = y0 + rng.random::<f64>() * (y1 - y0);
            out.push(Rock {
                x_m,
                y_m,
                diameter_m,
                height_m: self.height_ratio * diameter_m,
            });
        }
        Ok(out)
    }
}

/// Add rocks to a map: each rock's [`Rock::profile_m`] is added to the node heights under
/// its footprint. Rocks smaller than about two grid spacings are not resolved by the grid.
pub fn add_rocks(map: &mut HeightMap, rocks: &[Rock]) {
    for r in rocks {
        let e = 0.5 * r.diameter_m;
        map.add_fn((r.x_m - e, r.x_m + e), (r.y_m - e, r.y_m + e), |x, y| {
            r.profile_m((x - r.x_m).hypot(y - r.y_m))
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::Edge;
    use approx::assert_relative_eq;

    fn grid() -> GridSpec {
        GridSpec::covering(0.0, 0.0, 40.0, 30.0, 0.1).unwrap()
    }

    #[test]
    fn planes_have_the_asked_slope() {
        let g = GridSpec::covering(0.0, -2.0, 10.0, 4.0, 0.5).unwrap();
        let th = 2.2f64.to_radians();
        let m = inclined(g, th).unwrap();
        let s = m.sample(3.3, 0.7, Edge::Error).unwrap();
        assert_relative_eq!(s.dz_dx, th.tan(), epsilon = 1e-12);
        assert_relative_eq!(s.dz_dy, 0.0, epsilon = 1e-12);
        assert_relative_eq!(s.slope_rad(), th, epsilon = 1e-12);
        let m = side_slope(g, th).unwrap();
        let s = m.sample(3.3, 0.7, Edge::Error).unwrap();
        assert_relative_eq!(s.dz_dy, th.tan(), epsilon = 1e-12);
        assert!(s.normal().y < 0.0, "ground rising to +y tilts the normal to -y");
        assert!(
            inclined(g, 85f64.to_radians())
                .unwrap_err()
                .to_string()
                .contains("slope_x_rad")
        );
        assert!(flat(g, f64::NAN).is_err());
        assert_eq!(flat(g, 1.5).unwrap().height_range_m(), (1.5, 1.5));
    }

    #[test]
    fn crater_profile_is_continuous_with_the_asked_depth() {
        let c = Crater {
            x_m: 0.0,
            y_m: 0.0,
            diameter_m: 4.0,
            depth_m: 0.8,
            rim_height_m: 0.144,
        };
        assert_relative_eq!(c.profile_m(0.0), 0.144 - 0.8, epsilon = 1e-12);
        assert_relative_eq!(c.profile_m(2.0), 0.144, epsilon = 1e-12);
        assert_relative_eq!(c.profile_m(2.0 + 1e-9), 0.144, epsilon = 1e-6);
        assert_relative_eq!(c.profile_m(6.0), 0.0, epsilon = 1e-12);
        assert_eq!(c.profile_m(7.0), 0.0);
        assert!(c.profile_m(3.0) > 0.0 && c.profile_m(3.0) < 0.144);
    }

    #[test]
    fn crater_sizes_follow_the_power_law() {
        // Equilibrium density with D in [0.5, 8] m over a 40 m × 30 m map (padded by 12 m):
        // K (0.5^-2 − 8^-2) · 64 · 54 ≈ 1094 craters.
        let f = CraterField::lunar(1.0, 0.5, 8.0, 7).unwrap();
        let g = grid();
        let craters = f.sample(&g).unwrap();
        let expected = f.craters_per_m2() * (40.0 + 24.0) * (30.0 + 24.0);
        assert_eq!(craters.len(), expected.round() as usize);
        // Fraction with D ≥ 1 m: (1^-2 − 8^-2)/(0.5^-2 − 8^-2) = 0.2471; binomial sd ≈ 0.013,
        // so 4 sd is 0.052.
        let frac = craters.iter().filter(|c| c.diameter_m >= 1.0).count() as f64 / craters.len() as f64;
        assert!((frac - 0.2471).abs() < 0.052, "fraction ≥ 1 m: {frac}");
        for c in &craters {
            assert!((0.5..=8.0).contains(&c.diameter_m));
            let r = c.depth_m / c.diameter_m;
            assert!((0.1..=0.2).contains(&r), "d/D = {r}");
            assert_relative_eq!(c.rim_height_m, 0.18 * c.depth_m, epsilon = 1e-12);
        }
    }

    #[test]
    fn same_seed_same_terrain_other_seed_other_terrain() {
        let g = grid();
        let make = |seed| {
            let mut m = flat(g, 0.0).unwrap();
            add_craters(
                &mut m,
                &CraterField::lunar(0.2, 0.5, 5.0, seed).unwrap().sample(&g).unwrap(),
            );
            let rocks = RockField {
                abundance: 0.05,
                min_diameter_m: 0.2,
                max_diameter_m: 2.0,
                height_ratio: 0.5,
                seed,
            };
            add_rocks(&mut m, &rocks.sample(&g).unwrap());
            m
        };
        let a = make(1);
        assert_eq!(a, make(1));
        assert_ne!(a, make(2));
        let (lo, hi) = a.height_range_m();
        assert!(lo < -0.1 && hi > 0.1, "heights {lo}..{hi}");
    }

    #[test]
    fn rock_counts_and_cover_follow_golombek_rapp() {
        let f = RockField {
            abundance: 0.1,
            min_diameter_m: 0.1,
            max_diameter_m: 3.0,
            height_ratio: 0.5,
            seed: 3,
        };
        assert_relative_eq!(f.decay_per_m(), 1.79 + 1.52, epsilon = 1e-12);
        let g = grid();
        let rocks = f.sample(&g).unwrap();
        let area = (40.0 + 3.0) * (30.0 + 3.0);
        assert_eq!(rocks.len(), (f.rocks_per_m2() * area).round() as usize);
        // Area covered by the sampled rocks against k (e^{-q Dmin} − e^{-q Dmax}); the sum is
        // dominated by the few large rocks, so allow 15 %.
        let covered: f64 = rocks
            .iter()
            .map(|r| std::f64::consts::PI * r.diameter_m.powi(2) / 4.0)
            .sum();
        let want = f.covered_fraction() * area;
        assert!((covered / want - 1.0).abs() < 0.15, "covered {covered} m² vs {want} m²");
        // The table integrates n(D) accurately: compare with a fine midpoint rule in D.
        let q = f.decay_per_m();
        let steps = 200_000;
        let h = (3.0 - 0.1) / steps as f64;
        let direct: f64 = (0..steps)
            .map(|k| {
                let d = 0.1 + (k as f64 + 0.5) * h;
                4.0 * 0.1 * q / std::f64::consts::PI * (-q * d).exp() / (d * d) * h
            })
            .sum();
        assert_relative_eq!(f.rocks_per_m2(), direct, max_relative = 1e-5);
    }

    #[test]
    fn bad_field_parameters_are_errors() {
        assert!(CraterField::lunar(0.0, 0.5, 8.0, 1).is_err());
        assert!(
            CraterField::lunar(1.0, 8.0, 0.5, 1)
                .unwrap_err()
                .to_string()
                .contains("max_diameter_m")
        );
        let mut f = CraterField::lunar(1.0, 0.5, 8.0, 1).unwrap();
        f.depth_ratio = (0.3, 0.2);
        assert!(f.validate().unwrap_err().to_string().contains("depth_ratio.1"));
        let f = CraterField::lunar(1.0, 1e-4, 8.0, 1).unwrap();
        assert!(f.sample(&grid()).unwrap_err().to_string().contains("min_diameter_m"));
        let r = RockField {
            abundance: 0.7,
            min_diameter_m: 0.1,
            max_diameter_m: 1.0,
            height_ratio: 0.5,
            seed: 0,
        };
        assert!(r.validate().unwrap_err().to_string().contains("abundance"));
    }
}
