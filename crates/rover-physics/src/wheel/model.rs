//! The wheel–terrain model: stresses integrated into forces and moments (docs/model.md §3,
//! seed eqs. 8–21).

use super::geometry::WheelGeometry;
use super::stress::{
    Angles, bulldozing_coefficients, bulldozing_resistance, entry_angle, equivalent_stress, exit_angle,
    max_stress_angle, normal_stress_vers, pressure,
};
use crate::error::{PhysicsError, Range, Result, check, positive};
use crate::numeric::{GaussLegendre, sin_cos_vers};
use crate::soil::{PressureSinkage, Soil, janosi_hanamoto, janosi_hanamoto_with_decay};

mod lug;
mod rut;

use lug::LugEquivalent;
pub use lug::LugModel;
pub use rut::{RepetitiveLoading, Rut};

/// Default Gauss–Legendre nodes per integration segment. With the end-point substitution
/// described in [`WheelTerrain::forces`], 8 nodes keep Fx, Fz and Ty within 0.1 % of a
/// 512-node reference over the tested domain (see `tests/wheel_model.rs`).
pub const DEFAULT_NODES: usize = 8;

/// Nodes whose angles and stresses are computed in one pass before their terms are summed.
const CHUNK: usize = 16;

/// How the longitudinal and lateral shear combine.
///
/// Without a slip angle (jy = 0) the two are the same law, bit for bit. With one, only the
/// resultant law keeps the shear stress within the Mohr–Coulomb strength: the independent
/// form lets |(τx, τy)| reach √2 τmax, and the shear force over the load exceed the soil's
/// friction bound (|F|/W = 1.02 at λ 0.5, β 60° on KLS-1). So the resultant law is the
/// default.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShearMode {
    /// The seed's form (eqs. 12–13): Janosi–Hanamoto applied to jx and jy separately.
    Independent,
    /// Janosi–Hanamoto applied to the resultant displacement j = √(jx² + jy²), with the
    /// stress split by direction (Ishigami 2007's refinement); the modulus is
    /// K = √((Kx jx/j)² + (Ky jy/j)²). The default.
    #[default]
    Resultant,
}

/// The shear strength of the wheel–soil interface, τi = ca + σ tan δ, with adhesion ca and
/// interface friction angle δ (Yong, Fattah & Skiadas, Vehicle Traction Mechanics, 1984,
/// ch. 4; Wong, Theory of Ground Vehicles, 4th ed., 2008, §2.5, the shearing of a tyre or
/// rim surface on soil). A smooth rim slips on the soil where τi is below the soil's own
/// strength c + σ tan φ, so the shear is bounded by min(c + σ tan φ, ca + σ tan δ). On a
/// lugged wheel the soil trapped between the lugs shears on soil, and the soil's law holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interface {
    /// Interface friction angle δ \[rad\], in [0, π/2) (0: adhesion alone).
    pub friction_angle_rad: f64,
    /// Adhesion ca \[Pa\], ≥ 0.
    pub adhesion_pa: f64,
}

/// Parameters of the contact model, beyond the soil and the wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// a0 in θm = (a0 + a1 λ) θf \[-\]. Default 0.4 (Ishigami et al. 2007).
    pub a0: f64,
    /// a1 in θm = (a0 + a1 λ) θf \[-\]. Default 0.15 (Ishigami et al. 2007); Wong & Reece
    /// give a0 = 0.43, a1 = 0.32 for sand.
    pub a1: f64,
    /// Rebound ratio κ ∈ [0, 1] of the exit angle θr = −acos(1 − κ hs/r). Default 0, as
    /// the seed implies (θr = 0).
    pub rebound_ratio: f64,
    /// Slip-sinkage coefficient n1 of n = n0 + n1 λ (Ding et al. 2011) \[-\], for driving
    /// slip λ ≥ 0; under braking n = n0 (Ding et al. fitted it on driving wheels, and a
    /// negative slip would soften the soil's exponent toward zero). Default 0, the seed's
    /// model without slip-sinkage.
    pub slip_sinkage_n1: f64,
    /// How longitudinal and lateral shear combine. Default: the resultant law, which keeps
    /// the shear within Mohr–Coulomb at a slip angle (see [`ShearMode`]).
    pub shear: ShearMode,
    /// Gauss–Legendre nodes per segment, 2–512. Default [`DEFAULT_NODES`].
    pub nodes: usize,
    /// Whether side-face bulldozing enters the lateral force. Default true.
    pub bulldozing: bool,
    /// The wheel–soil interface strength, where it limits the shear on a smooth rim.
    /// Default `None`: the soil's strength alone (the seed's model).
    pub interface: Option<Interface>,
    /// Rut memory: with `Some`, a wheel that runs in the rut of a wheel before it meets soil
    /// that follows Wong's unload–reload law ([`RepetitiveLoading`]), in
    /// [`WheelTerrain::forces_in_rut`] and where the platform and the simulator pass ruts
    /// on. Default `None`: every wheel on virgin soil (the seed's model).
    pub rut_memory: Option<RepetitiveLoading>,
    /// How lugs act. Default: the seed's equivalent stress.
    pub lugs: LugModel,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            a0: 0.4,
            a1: 0.15,
            rebound_ratio: 0.0,
            slip_sinkage_n1: 0.0,
            shear: ShearMode::Resultant,
            nodes: DEFAULT_NODES,
            bulldozing: true,
            interface: None,
            rut_memory: None,
            lugs: LugModel::EquivalentStress,
        }
    }
}

impl ContactParams {
    /// Validate against a soil exponent n0: a0 ± |a1| ∈ [0, 1] so that θr ≤ θm ≤ θf for
    /// every slip in [−1, 1]; κ ∈ [0, 1]; n1 ∈ (−n0, 3 − n0) so that n stays in (0, 3); nodes in
    /// [2, 512].
    pub fn validate(&self, n0: f64) -> Result<()> {
        check("a0", self.a0, Range::Closed(0.0, 1.0))?;
        check("a1", self.a1, Range::Closed(-1.0, 1.0))?;
        let (lo, hi) = (self.a0 - self.a1.abs(), self.a0 + self.a1.abs());
        if lo < 0.0 || hi > 1.0 {
            return Err(PhysicsError::Inconsistent {
                field: "a0, a1".into(),
                reason: format!(
                    "a0 + a1 λ must stay in [0, 1] for slip in [-1, 1], but ranges over [{lo}, {hi}] with a0 = {}, a1 = {}",
                    self.a0, self.a1
                ),
            });
        }
        check("rebound_ratio", self.rebound_ratio, Range::Closed(0.0, 1.0))?;
        check("slip_sinkage_n1", self.slip_sinkage_n1, Range::Open(-n0, 3.0 - n0))?;
        if let Some(i) = self.interface {
            check(
                "interface_friction_angle_rad",
                i.friction_angle_rad,
                Range::ClosedOpen(0.0, std::f64::consts::FRAC_PI_2),
            )?;
            check("adhesion_pa", i.adhesion_pa, Range::ClosedOpen(0.0, f64::INFINITY))?;
        }
        if let LugModel::EquivalentRadius { height_ratio } = self.lugs {
            check("lug_height_ratio", height_ratio, Range::Closed(0.0, 1.0))?;
        }
        if let Some(r) = self.rut_memory {
            check("rut_k0_n_m3", r.k0_n_m3, Range::ClosedOpen(0.0, f64::INFINITY))?;
            check("rut_au_n_m4", r.au_n_m4, Range::ClosedOpen(0.0, f64::INFINITY))?;
            if r.k0_n_m3 == 0.0 && r.au_n_m4 == 0.0 {
                return Err(PhysicsError::Inconsistent {
                    field: "rut_k0_n_m3, rut_au_n_m4".into(),
                    reason: "both are zero: the unload-reload line would be flat".into(),
                });
            }
        }
        if !(2..=512).contains(&self.nodes) {
            return Err(PhysicsError::OutOfRange {
                field: "nodes".into(),
                value: self.nodes as f64,
                range: Range::Closed(2.0, 512.0),
            });
        }
        Ok(())
    }
}

/// Forces and moments on the wheel from the soil, with the contact angles.
///
/// Frame: x forward (direction of travel), y to the left, z up, about the wheel centre.
/// Fx is the drawbar pull, Fz the normal force that carries the load, Ty the driving
/// resistance torque the motor supplies. Fy opposes the lateral slip.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct WheelForces {
    /// Sinkage hs of the deepest point \[m\]: the lug tips' on a lugged wheel, the
    /// rim's on a smooth one.
    pub sinkage_m: f64,
    /// Sinkage of the rim between the lugs, hs − h \[m\]; negative where the rim stays
    /// above the surface. Equal to `sinkage_m` on a smooth wheel. Single-wheel tests often
    /// measure this one (the wheel's travel from the rim resting on the surface).
    pub rim_sinkage_m: f64,
    /// Contact angles of the outer (grouser-tip or smooth-rim) surface \[rad\].
    pub angles: Angles,
    /// Drawbar pull Fx \[N\].
    pub fx_n: f64,
    /// Lateral force Fy \[N\].
    pub fy_n: f64,
    /// Normal force Fz \[N\].
    pub fz_n: f64,
    /// Overturning moment Tx \[N m\].
    pub tx_nm: f64,
    /// Driving resistance torque Ty \[N m\].
    pub ty_nm: f64,
    /// Self-aligning moment Tz \[N m\].
    pub tz_nm: f64,
}

impl WheelForces {
    /// Tractive coefficient Fx/Fz \[-\] (0 without contact).
    pub fn tractive_coefficient(&self) -> f64 {
        if self.fz_n > 0.0 { self.fx_n / self.fz_n } else { 0.0 }
    }
}

/// One quadrature rule on [0, 1] in the four end-point maps used per segment.
#[derive(Debug, Clone)]
struct Rule {
    /// (t, w) pairs for: linear, singular at the left end (t = u²), singular at the right
    /// end (t = 1 − u²), singular at both ends (t = 3u² − 2u³).
    maps: [Vec<(f64, f64)>; 4],
}

impl Rule {
    /// The (t, w) pairs of a piece on [0, 1] whose integrand is singular at its left end
    /// (`left`), its right end (`right`), both or neither.
    #[inline]
    fn piece(&self, left: bool, right: bool) -> &[(f64, f64)] {
        &self.maps[usize::from(left) + 2 * usize::from(right)]
    }

    fn new(n: usize) -> Rule {
        let g = GaussLegendre::new(n);
        let pairs = |f: &dyn Fn(f64, f64) -> (f64, f64)| -> Vec<(f64, f64)> {
            g.nodes().iter().zip(g.weights()).map(|(&u, &w)| f(u, w)).collect()
        };
        Rule {
            maps: [
                pairs(&|u, w| (u, w)),
                pairs(&|u, w| (u * u, 2.0 * u * w)),
                pairs(&|u, w| (1.0 - u * u, 2.0 * u * w)),
                pairs(&|u, w| (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) * w)),
            ],
        }
    }
}

/// A wheel on a soil under a gravity: the validated, precomputed model.
#[derive(Debug, Clone)]
pub struct WheelTerrain {
    geom: WheelGeometry,
    soil: Soil,
    contact: ContactParams,
    gravity_m_s2: f64,
    rule: Rule,
    d1: f64,
    d2: f64,
    unit_weight: f64,
    n0: f64,
    /// The soil's pressure–sinkage law at this gravity (`Soil::pressure_sinkage_at`).
    law: PressureSinkage,
    /// Ding's lug model: the smooth wheel of the equivalent radius and the lugs' share.
    lug_eq: Option<Box<LugEquivalent>>,
}

/// Sums of the integrands over θ, before the prefactors.
#[derive(Default)]
struct Sums {
    fx: f64,
    fz: f64,
    ty: f64,
    fy_shear: f64,
    fy_bulldozing: f64,
    tx: f64,
    tz: f64,
    /// d(fz)/dhs, where asked for.
    dfz: f64,
}

impl Sums {
    /// The forces and moments of the sums into `out`, with the prefactors rs b and rs² b and
    /// the signs of the wheel frame (see [`WheelTerrain::forces`]); the lateral ones only
    /// with a slip angle (`lateral`, of sign `tan_beta`).
    fn scale_into(&self, out: &mut WheelForces, rs: f64, b: f64, lateral: bool, tan_beta: f64) {
        let rb = rs * b;
        let rrb = rs * rb;
        out.fx_n = rb * self.fx;
        out.fz_n = rb * self.fz;
        out.ty_nm = rrb * self.ty;
        if lateral {
            out.fy_n = -(rb * self.fy_shear + self.fy_bulldozing.copysign(tan_beta));
            out.tx_nm = -rrb * self.tx;
            out.tz_nm = -rrb * self.tz;
        }
    }
}

impl WheelTerrain {
    /// Bind a wheel, a soil and contact parameters under gravity g > 0 \[m s⁻²\].
    ///
    /// Fails where the contact parameters are invalid, or where the soil's pressure–sinkage
    /// modulus is not positive for this wheel's width over the whole slip range (a negative
    /// Bekker kc with kc/b + kφ ≤ 0).
    pub fn new(geom: WheelGeometry, soil: Soil, contact: ContactParams, gravity_m_s2: f64) -> Result<Self> {
        positive("gravity_m_s2", gravity_m_s2)?;
        let n0 = soil.pressure_sinkage().exponent();
        contact.validate(n0)?;
        for slip in [-1.0f64, 0.0, 1.0] {
            soil.modulus_for_width(
                geom.width_m(),
                n0 + contact.slip_sinkage_n1 * slip.max(0.0),
                gravity_m_s2,
            )?;
        }
        let (d1, d2) = bulldozing_coefficients(soil.friction_angle_rad());
        let lug_eq = LugEquivalent::new(&geom, &soil, &contact, gravity_m_s2)?.map(Box::new);
        Ok(WheelTerrain {
            lug_eq,
            unit_weight: soil.bulk_density_kg_m3() * gravity_m_s2,
            law: soil.pressure_sinkage_at(gravity_m_s2),
            geom,
            soil,
            rule: Rule::new(contact.nodes),
            contact,
            gravity_m_s2,
            d1,
            d2,
            n0,
        })
    }

    /// The wheel.
    pub fn geometry(&self) -> &WheelGeometry {
        &self.geom
    }
    /// The soil.
    pub fn soil(&self) -> &Soil {
        &self.soil
    }
    /// The contact parameters.
    pub fn contact(&self) -> &ContactParams {
        &self.contact
    }
    /// Gravity g \[m s⁻²\].
    pub fn gravity_m_s2(&self) -> f64 {
        self.gravity_m_s2
    }
    /// The soil's pressure–sinkage law as it holds at this gravity
    /// ([`Soil::pressure_sinkage_at`]).
    pub fn pressure_sinkage(&self) -> &PressureSinkage {
        &self.law
    }

    /// Sinkage exponent n = n0 + n1 λ at this slip (Ding et al. 2011), n0 under braking.
    #[inline]
    pub fn sinkage_exponent(&self, slip: f64) -> f64 {
        self.n0 + self.contact.slip_sinkage_n1 * slip.max(0.0)
    }

    /// Contact angles of the outer surface at sinkage hs \[m\] and slip λ.
    pub fn contact_angles(&self, sinkage_m: f64, slip: f64) -> Angles {
        let rs = self.geom.outer_radius_m();
        let entry = entry_angle(sinkage_m, rs);
        Angles {
            entry,
            max: max_stress_angle(entry, slip, self.contact.a0, self.contact.a1),
            exit: exit_angle(sinkage_m, rs, self.contact.rebound_ratio),
        }
    }

    /// Validate the operating point, then compute [`forces`](Self::forces).
    ///
    /// Ranges: hs ∈ [0, rs] m, λ ∈ [−1, 1], β ∈ (−π/2, π/2) rad.
    pub fn forces_checked(&self, sinkage_m: f64, slip: f64, slip_angle_rad: f64) -> Result<WheelForces> {
        check("sinkage_m", sinkage_m, Range::Closed(0.0, self.geom.outer_radius_m()))?;
        check_operating_point(slip, slip_angle_rad)?;
        Ok(self.forces(sinkage_m, slip, slip_angle_rad))
    }

    /// Forces and moments at sinkage hs \[m\], slip λ and slip angle β \[rad\] (seed
    /// eq. 18), without input checks (the hot path; see
    /// [`forces_checked`](Self::forces_checked) for the ranges).
    ///
    /// With rs the outer radius and σe the (equivalent) normal stress:
    /// - Fx = rs b ∫ (τx cos θ − σe sin θ) dθ, Fz = rs b ∫ (τx sin θ + σe cos θ) dθ,
    ///   Ty = rs² b ∫ τx dθ;
    /// - Fy = −∫ [rs b τy + sgn(β) Rb(z) (rs − z cos θ)] dθ;
    /// - Tx = −rs² b ∫ τy cos θ dθ, Tz = −rs² b ∫ τy sin θ dθ;
    ///
    /// from θr to θf, where τy is the shear along the lateral slip. The signs put Fy, Tx, Tz
    /// in the wheel frame (x forward, y left, z up) with Fy opposing the slip; the seed's
    /// eq. 18 gives Fy and Tz with τy taken along the slip.
    ///
    /// Quadrature: the contact is cut where the integrand has kinks, and each piece is
    /// integrated by Gauss–Legendre. Without a shear reversal the integrands are linear in
    /// the equivalent stress, so the tip's and the rim's stress distributions are integrated
    /// apart, each on [θr, θm] and [θm, θf] with the rear stresses taken from the front
    /// nodes (see `integrate_distribution`); under a reversal the contact is cut at every
    /// angle of both distributions and at the sign changes of jx. At an entry or exit angle
    /// the stress behaves as (θf − θ)^n, whose unbounded derivative slows Gauss–Legendre;
    /// the substitution θ = a + (b − a) u² toward that end (or 3u² − 2u³ for both ends)
    /// makes the integrand smooth.
    pub fn forces(&self, sinkage_m: f64, slip: f64, slip_angle_rad: f64) -> WheelForces {
        self.evaluate::<false>(sinkage_m, slip, slip_angle_rad).0
    }

    /// [`forces`](Self::forces), with the rate dFz/dhs \[N/m\] of the normal force with the
    /// sinkage: the derivative of the quadrature sum itself (not of the exact integral), so
    /// that Newton's method on Fz(hs) = W converges quadratically. `None` under a shear
    /// reversal (braking where jx changes sign inside the contact).
    pub fn forces_and_load_rate(&self, sinkage_m: f64, slip: f64, slip_angle_rad: f64) -> (WheelForces, Option<f64>) {
        self.evaluate::<true>(sinkage_m, slip, slip_angle_rad)
    }

    /// The body of [`forces`](Self::forces); with `RATE`, also dFz/dhs where
    /// [`forces_and_load_rate`](Self::forces_and_load_rate) says.
    #[inline(always)]
    fn evaluate<const RATE: bool>(&self, sinkage_m: f64, slip: f64, slip_angle_rad: f64) -> (WheelForces, Option<f64>) {
        debug_assert!(sinkage_m >= 0.0 && sinkage_m <= self.geom.outer_radius_m() * (1.0 + 1e-12));
        if let Some(eq) = &self.lug_eq {
            return (self.lug_equivalent_forces(eq, sinkage_m, slip, slip_angle_rad), None);
        }
        let rs = self.geom.outer_radius_m();
        let b = self.geom.width_m();
        let n = self.sinkage_exponent(slip);
        let k = self.law.modulus(b, n, self.soil.cohesion_pa(), self.unit_weight);
        let tip = self.contact_angles(sinkage_m, slip);
        let mut out = WheelForces {
            sinkage_m,
            rim_sinkage_m: if self.geom.has_grousers() {
                sinkage_m - self.geom.grousers().height_m
            } else {
                sinkage_m
            },
            angles: tip,
            ..WheelForces::default()
        };
        if tip.entry <= 0.0 {
            return (out, None);
        }

        // The rim between the grousers touches the soil once hs exceeds the grouser height.
        let rim = if self.geom.has_grousers() {
            let h = self.geom.grousers().height_m;
            let r = self.geom.radius_m();
            let hc = sinkage_m - h;
            (hc > 0.0).then(|| {
                let entry = entry_angle(hc, r);
                Angles {
                    entry,
                    max: max_stress_angle(entry, slip, self.contact.a0, self.contact.a1),
                    exit: exit_angle(hc, r, self.contact.rebound_ratio),
                }
            })
        } else {
            None
        };

        // Under braking the shear displacement changes sign inside the contact; the shear
        // stress turns over there within an angle of about K/rs.
        let reversals = if slip < 0.0 {
            shear_sign_changes(tip.entry, tip.exit, slip)
        } else {
            [None, None]
        };

        let mu = self.geom.area_ratio();
        let tip_share = if self.geom.has_grousers() { mu } else { 1.0 };
        let tip_part = Distribution::new::<RATE>(tip, rs, tip_share * k, true, self.contact.rebound_ratio);
        let tan_beta = slip_angle_rad.tan();
        let node = self.node_terms(
            tip.entry,
            (tip_part.sin_entry, tip_part.cos_entry, tip_part.vers_entry),
            rs,
            slip,
            tan_beta,
        );
        let mut s = Sums::default();
        let has_rate = if reversals.iter().all(Option::is_none) {
            // Without a shear reversal the integrands are linear in σe = μ σt + (1 − μ) σc
            // (τmax = c + σe tan φ, and τ is τmax times a function of the kinematics), so the
            // tip's distribution (with the cohesion and bulldozing of the whole envelope) and
            // the rim's are integrated apart, each on its own pieces.
            self.integrate_distribution::<RATE>(&mut s, &node, &tip_part, &tip_part.rates, n);
            if let Some(rim) = rim {
                let rim_part = Distribution::new::<RATE>(
                    rim,
                    self.geom.radius_m(),
                    (1.0 - mu) * k,
                    false,
                    self.contact.rebound_ratio,
                );
                self.integrate_distribution::<RATE>(&mut s, &node, &rim_part, &tip_part.rates, n);
            }
            RATE
        } else {
            self.integrate_pieces(&mut s, &node, &tip, rim.as_ref(), reversals, k, n);
            false
        };
        s.scale_into(&mut out, rs, b, node.lateral, tan_beta);
        let rb = rs * b;
        // Not finite only where an angle's rate is (a rebound exit angle at hs → 0).
        let rate = has_rate.then_some(rb * s.dfz).filter(|r| r.is_finite());
        (out, rate)
    }

    /// One stress distribution's share of the contact integrals, on its rear piece
    /// [θr, θm] and front piece [θm, θf].
    ///
    /// The rear region's stress is the front's at the equivalent angle
    /// θe = θf − (θ − θr)(θf − θm)/(θm − θr) (seed eq. 8), an affine map of [θr, θm] onto
    /// [θm, θf]. Both pieces use the rule that is dense toward their singular end, θr for the
    /// rear and θf for the front, so rear node i sits at θr + (θm − θr) tᵢ and its θe is front
    /// node i, θf − (θf − θm) tᵢ: one stress serves both, which halves the powers and
    /// removes the rear cosines.
    ///
    /// With `RATE`, also the derivative of the Fz sum with the sinkage, through the rates
    /// of the three angles (each node moves with them, and so do the piece lengths) and of
    /// the tip's entry angle `tip_rates.entry`, on which the shear displacement depends.
    #[inline(always)]
    fn integrate_distribution<const RATE: bool>(
        &self,
        s: &mut Sums,
        node: &NodeTerms,
        d: &Distribution,
        tip_rates: &AngleRates,
        n: f64,
    ) {
        let (a, rates) = (&d.angles, &d.rates);
        let front = a.entry - a.max;
        let rear = a.max - a.exit;
        let d_front = rates.entry - rates.max;
        let d_rear = rates.max - rates.exit;
        for chunk in self.rule.maps[1].chunks(CHUNK) {
            // The front nodes' angles and powers first, in a loop of their own: the library
            // calls of ln and exp then have little to save and restore around them.
            let mut front_nodes = [((0.0, 0.0, 0.0), 0.0, 0.0); CHUNK];
            for (slot, &(t, _)) in front_nodes.iter_mut().zip(chunk) {
                let trig = sin_cos_vers(a.entry - front * t);
                // r (cos θ − cos θf) without the cancellation of the cosines.
                let z = d.radius_m * (d.vers_entry - trig.2);
                *slot = (trig, z, pressure(d.modulus, z, n));
            }
            for (&(t, wt), &(trig, z, sigma)) in chunk.iter().zip(&front_nodes) {
                let th = a.entry - front * t;
                // z and σ = k zⁿ at front node i; the rear node shares them.
                let d_th = rates.entry - d_front * t;
                let d_sigma = if RATE && z > 0.0 {
                    let dz = d.radius_m * (d.sin_entry * rates.entry - trig.0 * d_th);
                    n * sigma * dz / z
                } else {
                    0.0
                };
                if front > 0.0 {
                    let rate = NodeRates {
                        weight: wt * d_front,
                        theta: d_th,
                        sigma: d_sigma,
                        tip_entry: tip_rates.entry,
                    };
                    node.add::<RATE>(s, wt * front, th, trig, sigma, d.envelope, rate);
                }
                if rear > 0.0 {
                    let th = a.exit + rear * t;
                    let rate = NodeRates {
                        weight: wt * d_rear,
                        theta: rates.exit + d_rear * t,
                        sigma: d_sigma,
                        tip_entry: tip_rates.entry,
                    };
                    node.add::<RATE>(s, wt * rear, th, sin_cos_vers(th), sigma, d.envelope, rate);
                }
            }
        }
    }

    /// The nodes of the pieces between consecutive breakpoints `bp` (sorted angles, each
    /// flagged where the integrand is singular), each as its angle, the angle's sine, cosine
    /// and versine, and its quadrature weight \[rad\].
    fn piece_nodes<'a>(&'a self, bp: &'a [(f64, bool)]) -> impl Iterator<Item = (f64, (f64, f64, f64), f64)> + 'a {
        bp.windows(2).filter(|w| w[1].0 - w[0].0 > 0.0).flat_map(move |w| {
            let ((lo, slo), (hi, shi)) = (w[0], w[1]);
            let len = hi - lo;
            self.rule.piece(slo, shi).iter().map(move |&(t, wt)| {
                let th = lo + len * t;
                (th, sin_cos_vers(th), wt * len)
            })
        })
    }

    /// The contact integrals under a shear reversal: the contact is cut at every entry,
    /// exit and maximum-stress angle and at each sign change of the shear displacement
    /// (treated as an end point like an entry angle), and the equivalent stress is
    /// evaluated at every node of every piece.
    #[allow(clippy::too_many_arguments)]
    fn integrate_pieces(
        &self,
        s: &mut Sums,
        node: &NodeTerms,
        tip: &Angles,
        rim: Option<&Angles>,
        reversals: [Option<f64>; 2],
        k: f64,
        n: f64,
    ) {
        // Breakpoints, each flagged singular (an entry or exit angle) or not.
        let mut bp = [(0.0f64, false); 8];
        let mut nb = 0;
        let mut add = |t: f64, singular: bool| {
            bp[nb] = (t, singular);
            nb += 1;
        };
        add(tip.exit, true);
        add(tip.max, false);
        add(tip.entry, true);
        if let Some(rim) = rim {
            add(rim.exit, true);
            add(rim.max, false);
            add(rim.entry, true);
        }
        for root in reversals.into_iter().flatten() {
            add(root, true);
        }
        let bp = &mut bp[..nb];
        bp.sort_by(|a, b| a.0.total_cmp(&b.0));

        let mu = self.geom.area_ratio();
        let (rs, r) = (self.geom.outer_radius_m(), self.geom.radius_m());
        let vers_rim_entry = rim.map_or(0.0, |a| sin_cos_vers(a.entry).2);
        for (th, trig, wq) in self.piece_nodes(bp) {
            let sigma_tip = normal_stress_vers(th, trig.2, tip, node.vers_entry, rs, k, n);
            let sigma = match rim {
                Some(rim) => equivalent_stress(
                    mu,
                    sigma_tip,
                    normal_stress_vers(th, trig.2, rim, vers_rim_entry, r, k, n),
                ),
                None if self.geom.has_grousers() => mu * sigma_tip,
                None => sigma_tip,
            };
            node.add::<false>(s, wq, th, trig, sigma, true, NodeRates::default());
        }
    }
}

/// One stress distribution on the contact: the tip's (or smooth rim's) on the outer radius,
/// or the rim's between the lugs, with its share of the pressure–sinkage modulus.
struct Distribution {
    angles: Angles,
    rates: AngleRates,
    radius_m: f64,
    sin_entry: f64,
    cos_entry: f64,
    /// 1 − cos θf.
    vers_entry: f64,
    /// k times the area share: 1 on a smooth rim, μ on the lug tips, 1 − μ on the rim.
    modulus: f64,
    /// Whether the cohesion and the side bulldozing act here: they belong to the whole
    /// contact envelope, which is the tip's.
    envelope: bool,
}

impl Distribution {
    /// The distribution with contact `angles` on a rim of `radius_m`, and with `RATE` the
    /// rates of its angles with the sinkage: θf = acos(1 − h/r), θr = −acos(1 − κ h/r)
    /// and θm = (a0 + a1 λ) θf, with h the sinkage of this rim (dh/dhs = 1).
    #[inline(always)]
    fn new<const RATE: bool>(angles: Angles, radius_m: f64, modulus: f64, envelope: bool, kappa: f64) -> Self {
        let (sin_entry, cos_entry, vers_entry) = sin_cos_vers(angles.entry);
        let rates = if RATE {
            let entry = 1.0 / (radius_m * sin_entry);
            let exit = if kappa > 0.0 {
                -kappa / (radius_m * (-angles.exit).sin())
            } else {
                0.0
            };
            AngleRates {
                entry,
                // θm/θf = a0 + a1 λ.
                max: angles.max / angles.entry * entry,
                exit,
            }
        } else {
            AngleRates::default()
        };
        Distribution {
            angles,
            rates,
            radius_m,
            sin_entry,
            cos_entry,
            vers_entry,
            modulus,
            envelope,
        }
    }
}

/// Rates of the contact angles with the sinkage, dθ/dhs \[rad/m\].
#[derive(Default)]
struct AngleRates {
    entry: f64,
    max: f64,
    exit: f64,
}

/// Rates with the sinkage at one node \[per m\]: of its quadrature weight, its angle, its
/// normal stress (Pa/m) and of the tip's entry angle.
#[derive(Default, Clone, Copy)]
struct NodeRates {
    weight: f64,
    theta: f64,
    sigma: f64,
    tip_entry: f64,
}

/// What every quadrature node needs besides its angle and normal stress: the shear
/// kinematics, the soil's strength and the bulldozing coefficients of one evaluation.
struct NodeTerms {
    entry: f64,
    sin_entry: f64,
    cos_entry: f64,
    /// 1 − cos θf.
    vers_entry: f64,
    rs: f64,
    /// vx/(rω): 1 − λ driving, 1/(1 + λ) braking.
    velocity_ratio: f64,
    tan_beta: f64,
    lateral: bool,
    cohesion_pa: f64,
    tan_phi: f64,
    kx: f64,
    ky: f64,
    shear: ShearMode,
    bulldozing: bool,
    /// (ca, tan δ) of the interface on a smooth rim.
    interface: Option<(f64, f64)>,
    unit_weight: f64,
    d1: f64,
    d2: f64,
}

impl WheelTerrain {
    /// The per-node constants of one force evaluation: the entry angle with its sine and
    /// cosine, the shear radius, the soil's shear terms and, on a smooth rim, the interface.
    #[inline]
    fn node_terms(
        &self,
        entry: f64,
        (sin_entry, cos_entry, vers_entry): (f64, f64, f64),
        rs: f64,
        slip: f64,
        tan_beta: f64,
    ) -> NodeTerms {
        NodeTerms {
            entry,
            sin_entry,
            cos_entry,
            vers_entry,
            rs,
            velocity_ratio: super::slip::velocity_ratio(slip),
            tan_beta,
            lateral: tan_beta != 0.0,
            cohesion_pa: self.soil.cohesion_pa(),
            tan_phi: self.soil.tan_friction(),
            kx: self.soil.shear_modulus_x_m(),
            ky: self.soil.shear_modulus_y_m(),
            shear: self.contact.shear,
            bulldozing: self.contact.bulldozing,
            interface: if self.geom.has_grousers() {
                None
            } else {
                self.contact
                    .interface
                    .map(|i| (i.adhesion_pa, i.friction_angle_rad.tan()))
            },
            unit_weight: self.unit_weight,
            d1: self.d1,
            d2: self.d2,
        }
    }
}

impl NodeTerms {
    /// Add one node at angle θ (with its sine and cosine), quadrature weight `wq` \[rad\]
    /// and normal stress σ \[Pa\] to the sums: the shear stresses from the displacements
    /// (seed eqs. 12–17) and their projections (seed eq. 18). With `envelope` the node also
    /// carries the cohesion and the side bulldozing (see [`Distribution`]).
    ///
    /// With `RATE`, also the node's term of dFz/dhs from its `rate`s: the product rule on
    /// wq (τx sin θ + σ cos θ), with ∂τx = sgn(jx) tan φ ∂σ (1 − e) + τmax e ∂jx / Kx,
    /// e = e^(−|jx|/Kx).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn add<const RATE: bool>(
        &self,
        s: &mut Sums,
        wq: f64,
        th: f64,
        (sin_t, cos_t, vers_t): (f64, f64, f64),
        sigma: f64,
        envelope: bool,
        rate: NodeRates,
    ) {
        let cohesion = if envelope { self.cohesion_pa } else { 0.0 };
        let mut tau_max = cohesion + sigma * self.tan_phi;
        let mut tan_eff = self.tan_phi;
        if let Some((ca, tan_delta)) = self.interface {
            let ti = ca + sigma * tan_delta;
            if ti < tau_max {
                tau_max = ti;
                tan_eff = tan_delta;
            }
        }
        let jx = self.rs * ((self.entry - th) - self.velocity_ratio * (self.sin_entry - sin_t));
        // The resultant law's (j, ux, uy, K, e^(−j/K)) where it applies, for the rate.
        let mut resultant = None;
        let mut jy = 0.0;
        let ((tau_x, decay), tau_y) = if self.lateral {
            jy = self.rs * self.velocity_ratio * (self.entry - th) * self.tan_beta;
            match self.shear {
                ShearMode::Independent => (
                    janosi_hanamoto_with_decay(tau_max, jx, self.kx),
                    janosi_hanamoto(tau_max, jy, self.ky),
                ),
                ShearMode::Resultant => {
                    let j = jx.hypot(jy);
                    if j > 0.0 {
                        let (ux, uy) = (jx / j, jy / j);
                        let kk = (self.kx * ux).hypot(self.ky * uy);
                        let (tau, e) = janosi_hanamoto_with_decay(tau_max, j, kk);
                        resultant = Some((j, ux, uy, kk, e, tau));
                        ((tau * ux, e), tau * uy)
                    } else {
                        ((0.0, 1.0), 0.0)
                    }
                }
            }
        } else {
            (janosi_hanamoto_with_decay(tau_max, jx, self.kx), 0.0)
        };
        if RATE {
            let d_jx = self.rs
                * ((rate.tip_entry - rate.theta)
                    - self.velocity_ratio * (self.cos_entry * rate.tip_entry - cos_t * rate.theta));
            let d_tau_x = match resultant {
                None => {
                    let sign = if jx < 0.0 { -1.0 } else { 1.0 };
                    sign * tan_eff * rate.sigma * (1.0 - decay) + tau_max * decay * d_jx / self.kx
                }
                Some((j, ux, uy, kk, e, tau)) => {
                    // τx = T ux with T = τmax (1 − e^(−j/K)), j = |(jx, jy)|, ux = jx/j and
                    // K = |(Kx ux, Ky uy)|: the chain rule through σ, jx and jy.
                    let d_jy = self.rs * self.velocity_ratio * (rate.tip_entry - rate.theta) * self.tan_beta;
                    let d_j = (jx * d_jx + jy * d_jy) / j;
                    let d_ux = (d_jx * j - jx * d_j) / (j * j);
                    let d_uy = (d_jy * j - jy * d_j) / (j * j);
                    let d_k = (self.kx * self.kx * ux * d_ux + self.ky * self.ky * uy * d_uy) / kk;
                    let d_t = tan_eff * rate.sigma * (1.0 - e) + tau_max * e * (d_j / kk - j * d_k / (kk * kk));
                    d_t * ux + tau * d_ux
                }
            };
            let g = tau_x * sin_t + sigma * cos_t;
            let d_g = d_tau_x * sin_t + (tau_x * cos_t - sigma * sin_t) * rate.theta + rate.sigma * cos_t;
            s.dfz += rate.weight * g + wq * d_g;
        }
        s.fx += wq * (tau_x * cos_t - sigma * sin_t);
        s.fz += wq * (tau_x * sin_t + sigma * cos_t);
        s.ty += wq * tau_x;
        if self.lateral {
            s.fy_shear += wq * tau_y;
            s.tx += wq * tau_y * cos_t;
            s.tz += wq * tau_y * sin_t;
            if envelope && self.bulldozing {
                let z = self.rs * (self.vers_entry - vers_t);
                let rb = bulldozing_resistance(z, self.cohesion_pa, self.unit_weight, self.d1, self.d2);
                s.fy_bulldozing += wq * rb * (self.rs - z * cos_t);
            }
        }
    }
}

/// Angles in (θr, θf) where the longitudinal shear displacement
/// g(θ) = (θf − θ) − q (sin θf − sin θ) (seed eq. 16 over rs, q = vx/(rω) = 1/(1 + λ))
/// changes sign, for a braking slip λ < 0. Besides the trivial root at θf, g is monotone on
/// the pieces cut at ±θc, θc = acos(1/q), where g' = q cos θ − 1 changes sign; so there is at
/// most one root on each piece that does not end at θf. Each is found by Newton's method
/// safeguarded by bisection.
fn shear_sign_changes(entry: f64, exit: f64, slip: f64) -> [Option<f64>; 2] {
    let k = super::slip::velocity_ratio(slip);
    let sin_entry = entry.sin();
    let g = |t: f64| (entry - t) - k * (sin_entry - t.sin());
    let tc = (1.0 / k).acos();
    let mut out = [None, None];
    let pieces = [(exit, (-tc).min(entry)), (exit.max(-tc), tc.min(entry))];
    for (slot, (a, b)) in out.iter_mut().zip(pieces) {
        // A piece ending at θf holds only the trivial root.
        if b - a <= 1e-12 || b >= entry {
            continue;
        }
        let (ga, gb) = (g(a), g(b));
        if ga == 0.0 || gb == 0.0 || ga.signum() == gb.signum() {
            continue;
        }
        let (mut lo, mut hi) = if ga < 0.0 { (a, b) } else { (b, a) };
        let mut t = 0.5 * (a + b);
        for _ in 0..50 {
            let gt = g(t);
            if gt < 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            let d = k * t.cos() - 1.0;
            let mut next = t - gt / d;
            let (mn, mx) = (lo.min(hi), lo.max(hi));
            if !(next > mn && next < mx) {
                next = 0.5 * (lo + hi);
            }
            if (next - t).abs() < 1e-14 {
                t = next;
                break;
            }
            t = next;
        }
        *slot = Some(t);
    }
    out
}

/// Check slip λ ∈ [−1, 1] and slip angle β ∈ (−π/2, π/2).
pub fn check_operating_point(slip: f64, slip_angle_rad: f64) -> Result<()> {
    check("slip", slip, Range::Closed(-1.0, 1.0))?;
    check(
        "slip_angle_rad",
        slip_angle_rad,
        Range::Open(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::shear_sign_changes;

    #[test]
    fn shear_sign_change_is_a_root_of_the_displacement() {
        for (entry, exit, slip) in [(0.74, -0.4, -0.1), (1.0, -0.2, -0.5), (0.3, -0.6, -0.05)] {
            let roots = shear_sign_changes(entry, exit, slip);
            let g = |t: f64| (entry - t) - super::super::slip::velocity_ratio(slip) * (entry.sin() - t.sin());
            let mut found = 0;
            for r in roots.into_iter().flatten() {
                assert!(r > exit && r < entry);
                assert!(g(r).abs() < 1e-12, "g({r}) = {}", g(r));
                found += 1;
            }
            // Count sign changes on a fine grid to check none is missed.
            let n = 20000;
            let grid: Vec<f64> = (0..n).map(|i| exit + (entry - exit) * i as f64 / n as f64).collect();
            let changes = grid.windows(2).filter(|w| g(w[0]).signum() != g(w[1]).signum()).count();
            assert_eq!(found, changes, "entry {entry} exit {exit} slip {slip}");
        }
    }
}
