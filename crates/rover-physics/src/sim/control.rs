//! The controller: path following (a waypoint polyline, the cross-track error and a
//! pure-pursuit steering law with lateral-slip compensation, seed §3.2) and the drive
//! (wheel-speed servos, the slip hold's drawbar load, the speed loop and the yaw-rate loop
//! of skid steering), with their linearization for the implicit step.

use super::contact::REST_SPEED_M_S;
use super::model::{ChassisMotion, RoverModel};
use super::scenario::{Drive, Scenario};
use crate::error::{PhysicsError, Result, positive};
use nalgebra::{DMatrix, DVector, Vector6};

/// Time constant of the crab-angle filter of the slip compensation \[s\].
pub const CRAB_FILTER_S: f64 = 2.0;

/// A polyline path in the horizontal plane (world x east, y north) \[m\].
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    points: Vec<[f64; 2]>,
    /// Cumulative length at each vertex \[m\].
    s: Vec<f64>,
}

/// Where a point projects on the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Arc length of the foot point \[m\].
    pub s_m: f64,
    /// Signed cross-track error, positive when the point lies left of the path \[m\].
    pub cross_track_m: f64,
    /// Direction of the path at the foot point, from +x counter-clockwise \[rad\].
    pub tangent_rad: f64,
}

impl Path {
    /// A path through at least two points, no two consecutive ones closer than 1 mm.
    pub fn new(points: Vec<[f64; 2]>) -> Result<Self> {
        if points.len() < 2 {
            return Err(PhysicsError::Inconsistent {
                field: "waypoints".into(),
                reason: format!("a path needs at least 2 waypoints, got {}", points.len()),
            });
        }
        let mut s = vec![0.0];
        for (i, w) in points.windows(2).enumerate() {
            let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            if d.is_nan() || d < 1e-3 {
                return Err(PhysicsError::Inconsistent {
                    field: "waypoints".into(),
                    reason: format!(
                        "waypoints {i} and {} are {d} m apart; they must be at least 1 mm apart",
                        i + 1
                    ),
                });
            }
            s.push(s[i] + d);
        }
        Ok(Path { points, s })
    }

    /// A straight line from `start` of length `length_m` > 0 toward `direction_rad` (from
    /// +x counter-clockwise).
    pub fn straight(start: [f64; 2], direction_rad: f64, length_m: f64) -> Result<Self> {
        positive("length_m", length_m)?;
        let (s, c) = direction_rad.sin_cos();
        Self::new(vec![start, [start[0] + length_m * c, start[1] + length_m * s]])
    }

    /// Total length \[m\].
    pub fn length_m(&self) -> f64 {
        *self.s.last().expect("two points at least")
    }

    /// The vertices.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// Nearest point of the path to (x, y). The last segment is extended beyond its end so
    /// that the error stays defined once the rover overshoots.
    pub fn project(&self, x: f64, y: f64) -> Projection {
        let mut best = (
            f64::INFINITY,
            Projection {
                s_m: 0.0,
                cross_track_m: 0.0,
                tangent_rad: 0.0,
            },
        );
        let n = self.points.len() - 1;
        for i in 0..n {
            let (a, b) = (self.points[i], self.points[i + 1]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = self.s[i + 1] - self.s[i];
            let (ux, uy) = (dx / len, dy / len);
            let mut t = (x - a[0]) * ux + (y - a[1]) * uy;
            let lo = if i == 0 { f64::NEG_INFINITY } else { 0.0 };
            let hi = if i == n - 1 { f64::INFINITY } else { len };
            t = t.clamp(lo, hi);
            let (px, py) = (a[0] + t * ux, a[1] + t * uy);
            let d = (x - px).hypot(y - py);
            if d < best.0 {
                let cross = ux * (y - a[1]) - uy * (x - a[0]);
                best = (
                    d,
                    Projection {
                        s_m: self.s[i] + t,
                        cross_track_m: cross,
                        tangent_rad: uy.atan2(ux),
                    },
                );
            }
        }
        best.1
    }

    /// The point at arc length s (clamped to the path, extended past the end along the last
    /// segment).
    pub fn point_at(&self, s_m: f64) -> [f64; 2] {
        let n = self.points.len() - 1;
        let i = match self.s.iter().position(|&si| si > s_m) {
            Some(0) => 0,
            Some(k) => (k - 1).min(n - 1),
            None => n - 1,
        };
        let (a, b) = (self.points[i], self.points[i + 1]);
        let len = self.s[i + 1] - self.s[i];
        let t = (s_m - self.s[i]) / len;
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    }
}

/// Pure-pursuit steering (Coulter 1992) on the course over ground.
///
/// The goal point lies a look-ahead distance Ld ahead of the rover's foot point on the
/// path. With α the angle from the rover's *course* (the direction of its velocity over
/// the ground, not its heading) to the goal, the commanded path curvature is
/// κ = 2 sin α / Ld and the yaw-rate command ψ̇ = κ v. Steering the course rather than the
/// heading is the lateral-slip compensation: on a side slope the rover crabs, its heading
/// turned uphill by the slip angle, while its course follows the line. The crab angle is
/// low-pass filtered (time constant 2 s, as a visual-odometry slip estimate would be) so
/// that the fast lateral velocity does not feed back into the steering.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PurePursuit {
    /// Look-ahead distance Ld \[m\].
    pub lookahead_m: f64,
    /// Largest yaw-rate command \[rad/s\].
    pub max_yaw_rate_rad_s: f64,
    /// Whether to steer the course (slip compensation on) or the heading (off).
    pub slip_compensation: bool,
}

impl Default for PurePursuit {
    /// Ld = 1 m (two to three rover lengths; shorter oscillates at 0.05 m/s with skid
    /// steering, longer cuts corners), |ψ̇| ≤ 0.2 rad/s.
    fn default() -> Self {
        PurePursuit {
            lookahead_m: 1.0,
            max_yaw_rate_rad_s: 0.2,
            slip_compensation: true,
        }
    }
}

impl PurePursuit {
    /// Validate.
    pub fn validate(&self) -> Result<()> {
        positive("lookahead_m", self.lookahead_m)?;
        positive("max_yaw_rate_rad_s", self.max_yaw_rate_rad_s)?;
        Ok(())
    }

    /// The direction steered: the heading ψ plus, with slip compensation, the crab angle
    /// (the angle from the heading to the velocity over the ground) \[rad\].
    pub fn steered_direction(&self, heading_rad: f64, crab_rad: f64) -> f64 {
        if self.slip_compensation {
            heading_rad + crab_rad
        } else {
            heading_rad
        }
    }

    /// The yaw-rate command \[rad/s\] for a rover at (x, y) steering the direction
    /// `course_rad` (from [`steered_direction`](Self::steered_direction)) at speed v \[m/s\].
    pub fn yaw_rate(&self, path: &Path, x: f64, y: f64, course_rad: f64, speed_m_s: f64) -> f64 {
        let p = path.project(x, y);
        let goal = path.point_at(p.s_m + self.lookahead_m);
        let course = course_rad;
        let bearing = (goal[1] - y).atan2(goal[0] - x);
        let alpha = crate::solar::wrap_pi(bearing - course);
        let dist = (goal[0] - x).hypot(goal[1] - y).max(1e-6);
        let kappa = 2.0 * alpha.sin() / dist;
        (kappa * speed_m_s).clamp(-self.max_yaw_rate_rad_s, self.max_yaw_rate_rad_s)
    }
}

/// Controller gains (documented in docs/dynamics.md).
struct Gains {
    /// Wheel speed servo, proportional \[N m s/rad\] and integral \[N m/rad\].
    servo: f64,
    servo_i: f64,
    /// Drawbar speed hold, proportional \[N s/m\] and integral \[N/m\].
    hold_p: f64,
    hold_i: f64,
    /// Speed loop integral \[1/s\].
    speed_i: f64,
    /// Yaw-rate loop integral \[1/s\].
    yaw_i: f64,
}

/// The drive and steering controller of a run, with its integrator states.
pub(super) struct DriveController {
    gains: Gains,
    /// The servo's proportional gain, at least 1 N m s/rad.
    servo: f64,
    /// Integral of the slip hold's speed error: the drawbar load \[N\].
    hold_int: f64,
    /// Integral of the speed loop: the wheel-speed offset \[m/s\].
    speed_int: f64,
    /// Integral of the yaw-rate loop \[rad/s\].
    yaw_int: f64,
    /// Filtered crab angle \[rad\].
    crab: f64,
    /// Integral of each wheel's servo: its motor torque at zero speed error \[N m\].
    servo_int: Vec<f64>,
}

impl DriveController {
    /// Gains for a rover of total mass `mass_kg` and outer wheel radius `rs`, with the
    /// integrators started at their steady values: the drawbar load `drawbar0_n` and each
    /// wheel's torque `torque0_nm` (zero with the drive off).
    pub(super) fn new(drive: &Drive, mass_kg: f64, rs: f64, wheels: usize, drawbar0_n: f64, torque0_nm: f64) -> Self {
        let gains = Gains {
            servo: 50.0 * mass_kg * rs * rs,
            servo_i: 50.0 * mass_kg * rs * rs / 0.5,
            hold_p: mass_kg / 0.5,
            hold_i: mass_kg / 0.5 / 2.0,
            speed_i: 0.5,
            yaw_i: 1.0,
        };
        let servo = gains.servo.max(1.0);
        DriveController {
            gains,
            servo,
            hold_int: drawbar0_n,
            speed_int: 0.0,
            yaw_int: 0.0,
            crab: 0.0,
            servo_int: vec![
                if matches!(drive, Drive::Off { .. }) {
                    0.0
                } else {
                    torque0_nm
                };
                wheels
            ],
        }
    }

    /// Start each wheel's servo integrator at its own torque \[N m\] (a settled start
    /// whose wheels carry different loads).
    pub(super) fn set_wheel_torques(&mut self, torques_nm: &[f64]) {
        for (s, &t) in self.servo_int.iter_mut().zip(torques_nm) {
            *s = t;
        }
    }

    /// One control step at the chassis motion `m`: the yaw-rate command from pure pursuit
    /// along the path (steering the filtered course), the motor torques into `tau` and
    /// `motor`, the slip hold's drawbar load on the chassis into `f_ext[0]`, and the
    /// controller's velocity feedback into the step matrix `dmat`. Advances the integrators
    /// by `dt`. Returns the drawbar load \[N\] (0 unless the slip hold is on).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn apply(
        &mut self,
        sc: &Scenario,
        model: &RoverModel,
        m: &ChassisMotion,
        x: f64,
        y: f64,
        v: &DVector<f64>,
        dt: f64,
        tau: &mut DVector<f64>,
        dmat: &mut DMatrix<f64>,
        f_ext: &mut [Vector6<f64>],
        motor: &mut [f64],
    ) -> f64 {
        let v_ref = match sc.drive {
            Drive::Slip { speed_m_s, .. } | Drive::Speed { speed_m_s } => speed_m_s,
            Drive::Off { .. } => 0.0,
        };
        let yaw_cmd = if matches!(sc.drive, Drive::Off { .. }) {
            0.0
        } else {
            let course = sc.controller.steered_direction(m.yaw, self.crab);
            sc.controller.yaw_rate(&sc.path, x, y, course, v_ref)
        };
        // Crab angle estimate: the angle from the heading to the horizontal velocity,
        // low-pass filtered.
        let vh = m.vlin.x.hypot(m.vlin.y);
        if vh > REST_SPEED_M_S {
            let meas = crate::solar::wrap_pi(m.vlin.y.atan2(m.vlin.x) - m.yaw);
            self.crab += (meas - self.crab) * (dt / CRAB_FILTER_S).min(1.0);
        }
        let yaw_u = yaw_cmd + self.yaw_int;
        let (xb, v_fwd) = (&m.xb, m.v_fwd);
        let gains = &self.gains;
        let servo = self.servo;
        let drawbar;
        match sc.drive {
            Drive::Slip { slip, speed_m_s } => {
                let k = servo;
                // ω = vx / (rs q), q = vx/(rω): 1 − λ driving, 1/(1 + λ) braking.
                let den = model.rs * crate::wheel::slip::velocity_ratio(slip);
                for (i, mi) in motor.iter_mut().enumerate() {
                    let d = model.wheel_dof[i];
                    let cmd = (v_fwd - model.wheel_y[i] * yaw_u) / den;
                    *mi = k * (cmd - v[d]) + self.servo_int[i];
                    self.servo_int[i] += gains.servo_i * (cmd - v[d]) * dt;
                    tau[d] += *mi;
                    dmat[(d, d)] -= k;
                    for a in 0..3 {
                        dmat[(d, 3 + a)] += k * xb[a] / den;
                    }
                }
                let load = gains.hold_p * (v_fwd - speed_m_s) + self.hold_int;
                drawbar = load;
                let f = -xb * load;
                f_ext[0] += Vector6::new(0.0, 0.0, 0.0, f.x, f.y, f.z);
                for a in 0..3 {
                    for b in 0..3 {
                        dmat[(3 + a, 3 + b)] -= gains.hold_p * xb[a] * xb[b];
                    }
                }
                self.hold_int += gains.hold_i * (v_fwd - speed_m_s) * dt;
            }
            Drive::Speed { speed_m_s } => {
                for (i, mi) in motor.iter_mut().enumerate() {
                    let d = model.wheel_dof[i];
                    let cmd = (speed_m_s + self.speed_int - model.wheel_y[i] * yaw_u) / model.rs;
                    *mi = servo * (cmd - v[d]) + self.servo_int[i];
                    self.servo_int[i] += gains.servo_i * (cmd - v[d]) * dt;
                    tau[d] += *mi;
                    dmat[(d, d)] -= servo;
                }
                self.speed_int += gains.speed_i * (speed_m_s - v_fwd) * dt;
                drawbar = 0.0;
            }
            Drive::Off { .. } => drawbar = 0.0,
        }
        self.yaw_int += gains.yaw_i * (yaw_cmd - m.yaw_rate) * dt;
        drawbar
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_gives_signed_cross_track() {
        let p = Path::new(vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]).unwrap();
        let a = p.project(5.0, 1.0);
        assert!((a.cross_track_m - 1.0).abs() < 1e-12 && (a.s_m - 5.0).abs() < 1e-12);
        let b = p.project(11.0, 5.0);
        assert!((b.cross_track_m + 1.0).abs() < 1e-12 && (b.s_m - 15.0).abs() < 1e-12);
        assert_eq!(p.point_at(15.0), [10.0, 5.0]);
        assert!((p.length_m() - 20.0).abs() < 1e-12);
    }

    #[test]
    fn pure_pursuit_turns_toward_the_line() {
        let p = Path::straight([0.0, 0.0], 0.0, 30.0).unwrap();
        let c = PurePursuit::default();
        // Left of the line, heading along it: turn right (negative yaw rate).
        assert!(c.yaw_rate(&p, 1.0, 0.2, 0.0, 0.05) < 0.0);
        assert!(c.yaw_rate(&p, 1.0, -0.2, 0.0, 0.05) > 0.0);
        assert_eq!(c.yaw_rate(&p, 1.0, 0.0, 0.0, 0.05), 0.0);
        // A rover crabbing 0.1 rad to the left of its heading steers right to hold the line.
        let course = c.steered_direction(0.0, 0.1);
        assert!(c.yaw_rate(&p, 1.0, 0.0, course, 0.05) < 0.0);
    }
}
