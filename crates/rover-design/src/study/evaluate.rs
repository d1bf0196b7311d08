//! Quasi-static evaluation of a wheel design over the driving states (seed eq. 23,
//! docs/model.md §5).
//!
//! In each state the rover drives steadily on a plane at the commanded slip. The static
//! wheel loads follow from the platform ([`Platform::wheel_loads`]); each wheel's sinkage,
//! drawbar pull and torque from its load equilibrium at that slip (zero slip angle: the
//! path controller holds the heading). The tractive coefficient of the state is
//! ΣFx/ΣFz; the power consumed is Pused = Σ ω Ty / η + P_avionics with ω = v/(r(1 − λ))
//! (seed eq. 23; under braking ω = v(1 + λ)/r, from the definition of λ in eq. 10), braking wheels contributing zero unless regenerative braking is on.
//! The power obtained, which depends on the attitude but not on the wheel, is computed once
//! per state by [`power_obtained`]. With rut memory in the contact parameters the rear
//! wheels run in the ruts of the front wheels (Wong's unload–reload law).

use super::platform::{DrivingState, Platform, WheelDesign};
use rover_physics::PhysicsError;
use rover_physics::soil::Soil;
use rover_physics::solar::{Attitude, Panel, Site, SubsolarModel, TimeGrid, series};
use rover_physics::wheel::{ContactParams, WheelTerrain};

/// One wheel in one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelState {
    /// Normal load \[N\].
    pub load_n: f64,
    /// Sinkage \[m\].
    pub sinkage_m: f64,
    /// Drawbar pull \[N\].
    pub drawbar_pull_n: f64,
    /// Driving torque \[N m\].
    pub torque_nm: f64,
}

/// A design in one driving state.
#[derive(Debug, Clone, PartialEq)]
pub struct StateEval {
    /// The four wheels (front-left, front-right, rear-left, rear-right).
    pub wheels: [WheelState; 4],
    /// Tractive coefficient ΣFx/ΣFz \[-\].
    pub tractive_coefficient: f64,
    /// Total drawbar pull \[N\].
    pub drawbar_pull_n: f64,
    /// Power consumed \[W\].
    pub power_used_w: f64,
    /// Power obtained \[W\].
    pub power_obtained_w: f64,
    /// Pobt − Pused \[W\].
    pub power_margin_w: f64,
    /// Largest wheel sinkage \[m\].
    pub max_sinkage_m: f64,
    /// Mean wheel torque \[N m\].
    pub mean_torque_nm: f64,
}

/// Everything fixed during a study: platform, soil, contact model, states and the power
/// obtained in each state.
#[derive(Debug, Clone)]
pub struct EvalContext {
    /// The platform.
    pub platform: Platform,
    /// The soil.
    pub soil: Soil,
    /// The contact-model parameters.
    pub contact: ContactParams,
    /// The driving states.
    pub states: Vec<DrivingState>,
    /// Mean power obtained over the mission's daylight in each state \[W\].
    pub power_obtained_w: Vec<f64>,
    /// Length of the mission's daylight \[s\].
    pub mission_daylight_s: f64,
}

/// Why a design could not be evaluated in a state.
#[derive(Debug, Clone, PartialEq)]
pub struct Infeasible {
    /// The state.
    pub state: String,
    /// The model's error (a buried wheel, for one).
    pub error: PhysicsError,
}

impl EvalContext {
    /// Evaluate a design in one state.
    pub fn evaluate_state(&self, design: &WheelDesign, k: usize) -> Result<StateEval, PhysicsError> {
        let state = &self.states[k];
        let geometry = design.geometry()?;
        let model = WheelTerrain::new(geometry, self.soil.clone(), self.contact, self.platform.gravity_m_s2)?;
        let loads = self.platform.wheel_loads(state.slope_rad, state.side_slope_rad)?;
        // ω = v/(rs q) with q = vx/(rω): 1 − λ driving (seed eq. 23), 1/(1 + λ) braking.
        let omega = state.speed_m_s / (geometry.outer_radius_m() * rover_physics::wheel::velocity_ratio(state.slip));
        let mut wheels = [WheelState {
            load_n: 0.0,
            sinkage_m: 0.0,
            drawbar_pull_n: 0.0,
            torque_nm: 0.0,
        }; 4];
        let mut warm = None;
        let mut motor_w = 0.0;
        // With rut memory the rear wheels run in the ruts of the front wheels on their side.
        let mut ruts: [Option<rover_physics::wheel::Rut>; 2] = [None, None];
        for (i, (w, &load)) in wheels.iter_mut().zip(&loads).enumerate() {
            let e = if self.contact.rut_memory.is_some() && i >= 2 {
                model.equilibrium_in_rut(load, state.slip, 0.0, None, ruts[i - 2].as_ref())?
            } else {
                model.equilibrium(load, state.slip, 0.0, warm)?
            };
            if i < 2 {
                ruts[i] = Some(model.rut_left(&e.forces, state.slip, None));
            }
            warm = Some(e.forces.sinkage_m);
            *w = WheelState {
                load_n: load,
                sinkage_m: e.forces.sinkage_m,
                drawbar_pull_n: e.forces.fx_n,
                torque_nm: e.forces.ty_nm,
            };
            let p = omega * e.forces.ty_nm / self.platform.motor_efficiency;
            motor_w += if self.platform.regenerative_braking {
                if p < 0.0 {
                    p * self.platform.motor_efficiency * self.platform.motor_efficiency
                } else {
                    p
                }
            } else {
                p.max(0.0)
            };
        }
        let fx: f64 = wheels.iter().map(|w| w.drawbar_pull_n).sum();
        let fz: f64 = loads.iter().sum();
        let power_used_w = motor_w + self.platform.avionics_w;
        let power_obtained_w = self.power_obtained_w[k];
        Ok(StateEval {
            tractive_coefficient: fx / fz,
            drawbar_pull_n: fx,
            power_used_w,
            power_obtained_w,
            power_margin_w: power_obtained_w - power_used_w,
            max_sinkage_m: wheels.iter().map(|w| w.sinkage_m).fold(0.0, f64::max),
            mean_torque_nm: wheels.iter().map(|w| w.torque_nm).sum::<f64>() / 4.0,
            wheels,
        })
    }

    /// Evaluate a design in every state; the first state where it fails makes it
    /// infeasible.
    pub fn evaluate(&self, design: &WheelDesign) -> Result<Vec<StateEval>, Infeasible> {
        (0..self.states.len())
            .map(|k| {
                self.evaluate_state(design, k).map_err(|error| Infeasible {
                    state: self.states[k].name.clone(),
                    error,
                })
            })
            .collect()
    }
}

/// The panel scene in a driving state's attitude (roll from the side slope, pitch from the
/// slope, the state's heading) and the time grid of one solar day from `start_tt_s`.
pub fn day_of_power<'a>(
    model: &'a dyn SubsolarModel,
    site: Site,
    panel: Panel,
    state: &DrivingState,
    start_tt_s: f64,
    step_s: f64,
) -> Result<(series::Scene<'a>, TimeGrid), PhysicsError> {
    let attitude = Attitude::from_degrees(
        state.side_slope_rad.to_degrees(),
        state.slope_rad.to_degrees(),
        state.heading_rad.to_degrees(),
    )?;
    let scene = series::Scene {
        model,
        site,
        panel,
        frame: attitude.frame(),
    };
    let grid = TimeGrid::new(start_tt_s, model.solar_day_s(), step_s)?;
    Ok((scene, grid))
}

/// Mean power a panel obtains over the daylight of one solar day at `site`, with the
/// rover's attitude in a driving state (roll from the side slope, pitch from the slope,
/// the state's heading) \[W\], with the length of that daylight \[s\]. Sampled every
/// `step_s` from `start_tt_s`.
pub fn power_obtained(
    model: &dyn SubsolarModel,
    site: Site,
    panel: Panel,
    state: &DrivingState,
    start_tt_s: f64,
    step_s: f64,
) -> Result<(f64, f64), PhysicsError> {
    let (scene, grid) = day_of_power(model, site, panel, state, start_tt_s, step_s)?;
    let samples = series::simulate(&scene, &grid);
    let s = series::summarize(&scene, &samples);
    let daylight_s = s.daylight_h * 3600.0;
    let mean = if daylight_s > 0.0 {
        s.energy_wh * 3600.0 / daylight_s
    } else {
        0.0
    };
    Ok((mean, daylight_s))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use rover_physics::soil::preset;
    use rover_physics::solar::{MeanMotion, Mount};

    /// The reference platform on KLS-1 in the five seed states, with the same power
    /// obtained `power_w` in every state.
    pub(crate) fn context_with_power(power_w: f64) -> EvalContext {
        EvalContext {
            platform: Platform::reference(),
            soil: preset("kls1").unwrap(),
            contact: ContactParams::default(),
            states: DrivingState::seed_states(),
            power_obtained_w: vec![power_w; 5],
            mission_daylight_s: 14.75 * 86400.0,
        }
    }

    fn ctx() -> EvalContext {
        context_with_power(25.0)
    }

    #[test]
    fn climbing_costs_torque_and_descending_saves_it() {
        let c = ctx();
        let r = c.evaluate(&WheelDesign::smooth(0.045, 0.06)).unwrap();
        let (flat, climb, descend, steep) = (&r[0], &r[1], &r[2], &r[4]);
        assert!((flat.wheels.iter().map(|w| w.load_n).sum::<f64>() - 20.0 * 1.625).abs() < 1e-9);
        // At a fixed slip the per-wheel torque follows the load; the sum of loads falls as
        // cos θ, so the totals barely move, but the rear wheels work harder uphill.
        assert!(climb.wheels[2].torque_nm > flat.wheels[2].torque_nm);
        assert!(descend.wheels[2].torque_nm < flat.wheels[2].torque_nm);
        assert!(steep.max_sinkage_m > flat.max_sinkage_m);
        assert!(flat.power_used_w > c.platform.avionics_w);
    }

    #[test]
    fn a_wheel_too_small_is_infeasible_with_the_state_named() {
        let e = ctx().evaluate(&WheelDesign::smooth(0.002, 0.002)).unwrap_err();
        assert_eq!(e.state, "flat");
        assert!(matches!(e.error, PhysicsError::Buried { .. }));
    }

    #[test]
    fn side_slope_toward_the_equator_raises_the_power_obtained() {
        let model = MeanMotion::seed_moon(0.0).unwrap();
        let site = Site::from_degrees(44.12, -19.51).unwrap();
        let panel = Panel::new(0.1, 0.27, Mount::Horizontal).unwrap();
        let states = DrivingState::seed_states();
        let (flat, day) = power_obtained(&model, site, panel, &states[0], 0.0, 3600.0).unwrap();
        let (side, _) = power_obtained(&model, site, panel, &states[3], 0.0, 3600.0).unwrap();
        assert!(side > flat, "{side} vs {flat}");
        // Daylight is about half a synodic month at 44° N.
        assert!((day / 86400.0 - 14.77).abs() < 0.3, "{}", day / 86400.0);
    }
}
