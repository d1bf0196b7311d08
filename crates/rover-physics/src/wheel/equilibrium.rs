//! Load equilibrium: the sinkage at which the normal force carries the load (docs/model.md §3).

use super::model::{WheelForces, WheelTerrain, check_operating_point};
use crate::error::{PhysicsError, Result, check, positive};

/// Relative tolerance on the normal force: |Fz − W| ≤ `LOAD_TOLERANCE` · W.
///
/// 1e-7 sits an order of magnitude below the default quadrature's own error in Fz on a
/// smooth wheel (under 1e-6 of Fz against a 512-node rule) and 200 times below it on lugged
/// wheels (2e-5), so the solve adds nothing visible to the model's discretization error.
/// From a warm start 0.1 % off, one Newton step lands within about 1e-8.
pub const LOAD_TOLERANCE: f64 = 1e-7;
/// The relative residual from which a Newton step is expected to land within
/// [`LOAD_TOLERANCE`]: from ε the step leaves about 10⁻² ε², 4·10⁻⁸ at ε = 2·10⁻³ (measured
/// over loads of 5–150 N and slips of −0.5–0.9 on the seed's wheel: 8·10⁻³ ε²).
const NEWTON_LANDS: f64 = 1.5e-3;
/// Maximum number of force evaluations in one solve.
pub const MAX_ITERATIONS: usize = 60;

/// The solution of a load-equilibrium solve.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Equilibrium {
    /// The normal load W carried \[N\].
    pub load_n: f64,
    /// Forces and moments at the equilibrium sinkage.
    pub forces: WheelForces,
    /// Force evaluations used.
    pub iterations: usize,
}

impl Equilibrium {
    /// Drawbar pull per unit load Fx/W \[-\].
    pub fn dp_per_w(&self) -> f64 {
        self.forces.fx_n / self.load_n
    }
}

impl WheelTerrain {
    /// Normal force at the largest admissible sinkage, hs = rs: the most the wheel can
    /// carry at this slip and slip angle \[N\].
    pub fn max_load_n(&self, slip: f64, slip_angle_rad: f64) -> f64 {
        self.forces(self.geometry().outer_radius_m(), slip, slip_angle_rad).fz_n
    }

    /// The sinkage hs at which Fz(hs) = W, for load W > 0 \[N\], slip λ ∈ [−1, 1] and slip
    /// angle β ∈ (−π/2, π/2) \[rad\].
    ///
    /// Method: bracketed, safeguarded Newton steps in log–log coordinates. Fz grows roughly
    /// as a power of hs (Bekker's closed form gives W ∝ hs^(n+½) for a smooth rigid wheel),
    /// so ln Fz is nearly linear in ln hs. The step uses the local exponent
    /// d ln Fz / d ln hs from the model's rate dFz/dhs where it has one
    /// ([`forces_and_load_rate`](Self::forces_and_load_rate): everywhere but under a shear
    /// reversal), else the secant through the last two points, else Bekker's
    /// n + ½. Every evaluation narrows a bracket [lo, hi] with Fz(lo) < W < Fz(hi); a step
    /// that leaves the bracket is replaced by bisection. The first guess is `warm_start_m` (a
    /// previous solution) when given, else Bekker's closed form. Converged when
    /// |Fz − W| ≤ [`LOAD_TOLERANCE`] · W.
    ///
    /// Errors: invalid inputs; [`PhysicsError::Buried`] when even hs = rs does not carry W;
    /// [`PhysicsError::NoConvergence`] after [`MAX_ITERATIONS`] evaluations or when the steps
    /// stall first, with the evaluations made and the smallest |Fz − W| reached.
    pub fn equilibrium(
        &self,
        load_n: f64,
        slip: f64,
        slip_angle_rad: f64,
        warm_start_m: Option<f64>,
    ) -> Result<Equilibrium> {
        self.solve_load(load_n, slip, slip_angle_rad, warm_start_m, MAX_ITERATIONS)
    }

    /// [`equilibrium`](Self::equilibrium) for a wheel running in `rut` (see
    /// [`forces_in_rut`](Self::forces_in_rut)); the sinkage is measured from the original
    /// surface. Without rut memory in the contact parameters, or with `None`, the same as
    /// [`equilibrium`](Self::equilibrium). The steps are secants (the rut's forces have no
    /// load rate).
    pub fn equilibrium_in_rut(
        &self,
        load_n: f64,
        slip: f64,
        slip_angle_rad: f64,
        warm_start_m: Option<f64>,
        rut: Option<&super::Rut>,
    ) -> Result<Equilibrium> {
        match rut {
            Some(r) if self.contact().rut_memory.is_some() => self.solve_load_with(
                load_n,
                slip,
                slip_angle_rad,
                warm_start_m.or(Some(r.depth_m.clamp(0.0, self.geometry().outer_radius_m()))),
                MAX_ITERATIONS,
                &|h, _| (self.forces_in_rut(h, slip, slip_angle_rad, Some(r)), None),
            ),
            _ => self.equilibrium(load_n, slip, slip_angle_rad, warm_start_m),
        }
    }

    /// [`equilibrium`](Self::equilibrium) with at most `max_iterations` force evaluations.
    fn solve_load(
        &self,
        load_n: f64,
        slip: f64,
        slip_angle_rad: f64,
        warm_start_m: Option<f64>,
        max_iterations: usize,
    ) -> Result<Equilibrium> {
        self.solve_load_with(
            load_n,
            slip,
            slip_angle_rad,
            warm_start_m,
            max_iterations,
            &|h, rate| {
                if rate {
                    self.forces_and_load_rate(h, slip, slip_angle_rad)
                } else {
                    (self.forces(h, slip, slip_angle_rad), None)
                }
            },
        )
    }

    /// The solve with forces from `eval`, which also gives the load rate, where there is
    /// one, when its second argument asks for it.
    fn solve_load_with(
        &self,
        load_n: f64,
        slip: f64,
        slip_angle_rad: f64,
        warm_start_m: Option<f64>,
        max_iterations: usize,
        eval: &dyn Fn(f64, bool) -> (WheelForces, Option<f64>),
    ) -> Result<Equilibrium> {
        positive("load_n", load_n)?;
        check_operating_point(slip, slip_angle_rad)?;
        let h_max = self.geometry().outer_radius_m();
        let guess = match warm_start_m {
            Some(h) => check("warm_start_m", h, crate::Range::Closed(0.0, h_max))?,
            None => self.initial_sinkage_guess(load_n, slip),
        };
        let mut h = guess.clamp(h_max * 1e-9, h_max);
        let (mut lo, mut f_lo) = (0.0f64, 0.0f64);
        let (mut hi, mut f_hi) = (f64::NAN, f64::NAN);
        let mut prev: Option<(f64, f64)> = None;
        let p0 = self.sinkage_exponent(slip) + 0.5;
        let mut best: Option<(f64, WheelForces)> = None;
        let mut iterations = 0;
        // Whether the next evaluation needs the load rate: not where it will converge.
        let mut want_rate = true;
        for it in 1..=max_iterations {
            iterations = it;
            let (f, rate) = eval(h, want_rate);
            let fz = f.fz_n;
            let resid = (fz - load_n).abs();
            if best.is_none_or(|(r, _)| resid < r) {
                best = Some((resid, f));
            }
            if resid <= LOAD_TOLERANCE * load_n {
                return Ok(Equilibrium {
                    load_n,
                    forces: f,
                    iterations: it,
                });
            }
            if fz < load_n {
                if h >= h_max {
                    return Err(PhysicsError::Buried {
                        load_n,
                        radius_m: h_max,
                        max_load_n: fz,
                    });
                }
                lo = h;
                f_lo = fz;
            } else {
                hi = h;
                f_hi = fz;
            }
            // Newton's step in log-log space where the model gives dFz/dhs, else the secant
            // from the last two points, else the power-law exponent of Bekker's closed form.
            let newton = rate.map(|d| d * h / fz).filter(|s| s.is_finite() && *s > 0.05);
            let secant = match prev {
                Some((hp, fp)) if fp > 0.0 && fz > 0.0 && hp != h => {
                    Some((fz / fp).ln() / (h / hp).ln()).filter(|s| s.is_finite() && *s > 0.05)
                }
                _ => None,
            };
            let slope = newton.or(secant).unwrap_or(p0);
            // A Newton step from a relative residual ε lands within about 10⁻² ε² (ln Fz is
            // nearly linear in ln hs), below the tolerance for ε ≤ `NEWTON_LANDS`: the
            // evaluation there only confirms, and needs no rate. Should it not converge after
            // all, the step from it is the secant.
            want_rate = !(newton.is_some() && resid <= NEWTON_LANDS * load_n);
            prev = Some((h, fz));
            let mut next = if fz > 0.0 {
                h * (load_n / fz).powf(1.0 / slope)
            } else {
                2.0 * h
            };
            let upper = if hi.is_nan() { h_max } else { hi };
            if !(next > lo && next < upper && next.is_finite()) {
                next = if hi.is_nan() {
                    // No upper bracket yet: try the largest admissible sinkage.
                    if next >= h_max || !next.is_finite() {
                        h_max
                    } else {
                        0.5 * (lo + h_max)
                    }
                } else if lo > 0.0 {
                    (lo * hi).sqrt()
                } else {
                    0.5 * hi
                };
            }
            // Regula falsi in log space once bracketed, when the secant stalls.
            if !hi.is_nan() && lo > 0.0 && f_lo > 0.0 && (next - h).abs() < 1e-15 * h {
                let t = (load_n / f_lo).ln() / (f_hi / f_lo).ln();
                next = lo * (hi / lo).powf(t);
            }
            if (next - h).abs() <= 1e-15 * h {
                break;
            }
            h = next;
        }
        let residual = best.map_or(f64::NAN, |(r, _)| r);
        Err(PhysicsError::NoConvergence {
            what: "load equilibrium".into(),
            iterations,
            residual,
        })
    }

    /// Bekker's closed form for a smooth rigid wheel without shear,
    /// W = (3 − n)/3 · b k √(2 r) · z^(n + ½), solved for z. For a lugged wheel the rim
    /// carries most of the load once it touches, so the guess is the grouser height plus
    /// the rim's Bekker sinkage.
    fn initial_sinkage_guess(&self, load_n: f64, slip: f64) -> f64 {
        let g = self.geometry();
        let n = self.sinkage_exponent(slip);
        let k = self.pressure_sinkage().modulus(
            g.width_m(),
            n,
            self.soil().cohesion_pa(),
            self.soil().bulk_density_kg_m3() * self.gravity_m_s2(),
        );
        let coef = (3.0 - n) / 3.0 * g.width_m() * k * (2.0 * g.radius_m()).sqrt();
        let mut z = (load_n / coef).powf(1.0 / (n + 0.5));
        if g.has_grousers() {
            z += g.grousers().height_m;
        }
        if z.is_finite() && z > 0.0 {
            z.min(g.outer_radius_m())
        } else {
            0.5 * g.outer_radius_m()
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::PhysicsError;
    use crate::soil::preset;
    use crate::wheel::{ContactParams, WheelGeometry, WheelTerrain};

    /// A smooth wheel of radius r and width b \[m\] on KLS-1 under Earth's gravity.
    fn smooth_on_kls1(r: f64, b: f64) -> WheelTerrain {
        WheelTerrain::new(
            WheelGeometry::smooth(r, b).unwrap(),
            preset("kls1").unwrap(),
            ContactParams::default(),
            9.81,
        )
        .unwrap()
    }

    #[test]
    fn regression_a_60_m_wheel_converges() {
        // A radius and width given in millimetres for metres (60, 100): the sinkage of
        // 10⁻⁷ m made cos θ − cos θf cancel to eight digits, Fz noisy at 10⁻⁷ W, and the
        // solve stopped after two evaluations ("did not converge in 2 iterations").
        let m = smooth_on_kls1(60.0, 100.0);
        for (load, slip) in [(48.0, 0.5), (48.0, 0.1), (1.0, 0.0), (10.0, -0.5), (1e6, 0.3)] {
            let e = m.equilibrium(load, slip, 0.0, None).unwrap();
            assert!(
                (e.forces.fz_n - load).abs() <= super::LOAD_TOLERANCE * load,
                "{load} {slip}: {e:?}"
            );
            assert!(e.iterations <= 6, "{load} {slip}: {} evaluations", e.iterations);
        }
    }

    #[test]
    fn an_unconverged_solve_reports_its_evaluations_and_best_residual() {
        let m = smooth_on_kls1(0.06, 0.10);
        // A cold start from twice the equilibrium sinkage: two evaluations are too few.
        let h = m.equilibrium(48.0, 0.5, 0.0, None).unwrap().forces.sinkage_m;
        let far = m.forces(2.0 * h, 0.5, 0.0).fz_n;
        let near = m.solve_load(48.0, 0.5, 0.0, Some(2.0 * h), 2);
        match near {
            Err(PhysicsError::NoConvergence {
                what,
                iterations,
                residual,
            }) => {
                assert_eq!(what, "load equilibrium");
                assert_eq!(iterations, 2);
                // The better of the two points, closer than the start.
                assert!(residual > 0.0 && residual < (far - 48.0).abs(), "{residual}");
            }
            other => panic!("expected NoConvergence, got {other:?}"),
        }
        let e = m.solve_load(48.0, 0.5, 0.0, Some(2.0 * h), 2).unwrap_err().to_string();
        assert!(
            e.starts_with("load equilibrium did not converge in 2 iterations (residual "),
            "{e}"
        );
        // With the full budget the same start converges.
        assert!(m.equilibrium(48.0, 0.5, 0.0, Some(2.0 * h)).is_ok());
    }
}
