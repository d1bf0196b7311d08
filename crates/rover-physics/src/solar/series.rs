//! Time series of the Sun and of panel power at a site, their summary (sunrise, sunset,
//! daylight, mean and maximum power, energy), and the energy map by latitude and month
//! (seed Fig. 22).

use super::panel::{BodyFrame, Panel};
use super::time::{SECONDS_PER_DAY, UtcDateTime};
use super::{Site, SubsolarModel, sun_at_site};
use crate::error::{PhysicsError, Range, Result, check};

/// The most samples one series may hold (≈ 19 lunar days at 1 s steps).
pub const MAX_SAMPLES: usize = 50_000_000;

/// A uniform time grid: `start_tt_s`, `start + step`, … up to and including the last
/// instant not after `start + duration`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeGrid {
    start_tt_s: f64,
    duration_s: f64,
    step_s: f64,
}

impl TimeGrid {
    /// A grid starting at `start_tt_s` (TT seconds since J2000.0) lasting `duration_s` > 0
    /// with steps `step_s` > 0, at most [`MAX_SAMPLES`] samples.
    pub fn new(start_tt_s: f64, duration_s: f64, step_s: f64) -> Result<Self> {
        check("start_tt_s", start_tt_s, Range::Closed(-1e10, 1e10))?;
        check("duration_s", duration_s, Range::Open(0.0, 1e10))?;
        check("step_s", step_s, Range::Open(0.0, f64::INFINITY))?;
        let n = (duration_s / step_s).floor() + 1.0;
        if n > MAX_SAMPLES as f64 {
            return Err(PhysicsError::OutOfRange {
                field: "step_s".into(),
                value: step_s,
                range: Range::Closed(duration_s / (MAX_SAMPLES as f64 - 1.0), f64::INFINITY),
            });
        }
        Ok(Self {
            start_tt_s,
            duration_s,
            step_s,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        (self.duration_s / self.step_s * (1.0 + 1e-12)).floor() as usize + 1
    }

    /// Never empty (kept for the `len` convention).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The i-th instant.
    pub fn at(&self, i: usize) -> f64 {
        self.start_tt_s + i as f64 * self.step_s
    }

    /// Start \[TT s since J2000.0\].
    pub fn start_tt_s(&self) -> f64 {
        self.start_tt_s
    }
    /// Duration \[s\].
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }
    /// Step \[s\].
    pub fn step_s(&self) -> f64 {
        self.step_s
    }
}

/// One sample of the series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Instant \[TT s since J2000.0\].
    pub tt_s: f64,
    /// Sun elevation \[rad\].
    pub elevation_rad: f64,
    /// Sun azimuth from north, clockwise \[rad\].
    pub azimuth_rad: f64,
    /// Incidence angle on the panel \[rad\].
    pub incidence_rad: f64,
    /// Irradiance at normal incidence \[W m⁻²\].
    pub irradiance_w_m2: f64,
    /// Panel power \[W\].
    pub power_w: f64,
}

/// Everything the series needs besides time.
#[derive(Clone, Copy)]
pub struct Scene<'a> {
    /// Subsolar model.
    pub model: &'a dyn SubsolarModel,
    /// Site.
    pub site: Site,
    /// Panel.
    pub panel: Panel,
    /// Rover body axes (from its attitude).
    pub frame: BodyFrame,
}

impl Scene<'_> {
    /// The sample at one instant.
    pub fn sample(&self, tt_s: f64) -> Sample {
        let sun = sun_at_site(&self.site, &self.model.subsolar(tt_s));
        let out = self.panel.output(&self.frame, &sun);
        Sample {
            tt_s,
            elevation_rad: sun.elevation_rad,
            azimuth_rad: sun.azimuth_rad,
            incidence_rad: out.incidence_rad,
            irradiance_w_m2: sun.irradiance_w_m2,
            power_w: out.power_w,
        }
    }

    fn elevation(&self, tt_s: f64) -> f64 {
        sun_at_site(&self.site, &self.model.subsolar(tt_s)).elevation_rad
    }
}

/// Sample the scene on the grid.
pub fn simulate(scene: &Scene<'_>, grid: &TimeGrid) -> Vec<Sample> {
    (0..grid.len()).map(|i| scene.sample(grid.at(i))).collect()
}

/// Summary of a series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// First sunrise in the span (elevation crossing 0 upward), refined by bisection to
    /// 0.01 s \[TT s\].
    pub sunrise_tt_s: Option<f64>,
    /// First sunset in the span (downward crossing) \[TT s\].
    pub sunset_tt_s: Option<f64>,
    /// Time with the Sun above the horizon \[h\] (crossings interpolated linearly).
    pub daylight_h: f64,
    /// Time-mean power over the span (trapezoidal rule) \[W\].
    pub mean_power_w: f64,
    /// Largest sampled power \[W\].
    pub max_power_w: f64,
    /// Energy collected over the span \[Wh\].
    pub energy_wh: f64,
    /// Mean power × the body's mean solar day: the energy per lunar day \[Wh\].
    pub energy_per_solar_day_wh: f64,
}

/// Bisect for the instant the Sun crosses the horizon between `t0` and `t1` (> t0), the
/// elevation being positive at exactly one of them.
fn refine_crossing(scene: &Scene<'_>, t0: f64, t1: f64) -> f64 {
    let (mut lo, mut hi) = (t0, t1);
    let up_at_lo = scene.elevation(lo) > 0.0;
    while hi - lo > 0.01 {
        let mid = 0.5 * (lo + hi);
        if (scene.elevation(mid) > 0.0) == up_at_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Summarise a series computed by [`simulate`].
pub fn summarize(scene: &Scene<'_>, samples: &[Sample]) -> Summary {
    let mut sunrise = None;
    let mut sunset = None;
    let mut daylight_s = 0.0;
    let mut energy_j = 0.0;
    let mut max_p: f64 = 0.0;
    for (i, s) in samples.iter().enumerate() {
        max_p = max_p.max(s.power_w);
        if i == 0 {
            continue;
        }
        let p = &samples[i - 1];
        let dt = s.tt_s - p.tt_s;
        energy_j += 0.5 * (p.power_w + s.power_w) * dt;
        let (a, b) = (p.elevation_rad, s.elevation_rad);
        if a > 0.0 && b > 0.0 {
            daylight_s += dt;
        } else if (a > 0.0) != (b > 0.0) {
            let frac = a / (a - b);
            if b > 0.0 {
                daylight_s += dt * (1.0 - frac);
                if sunrise.is_none() {
                    sunrise = Some(refine_crossing(scene, p.tt_s, s.tt_s));
                }
            } else {
                daylight_s += dt * frac;
                if sunset.is_none() {
                    sunset = Some(refine_crossing(scene, p.tt_s, s.tt_s));
                }
            }
        }
    }
    let span = samples.last().map_or(0.0, |l| l.tt_s) - samples.first().map_or(0.0, |f| f.tt_s);
    let mean = if span > 0.0 {
        energy_j / span
    } else {
        samples.first().map_or(0.0, |s| s.power_w)
    };
    Summary {
        sunrise_tt_s: sunrise,
        sunset_tt_s: sunset,
        daylight_h: daylight_s / 3600.0,
        mean_power_w: mean,
        max_power_w: max_p,
        energy_wh: energy_j / 3600.0,
        energy_per_solar_day_wh: mean * scene.model.solar_day_s() / 3600.0,
    }
}

/// One cell of the energy map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapCell {
    /// Latitude \[rad\].
    pub latitude_rad: f64,
    /// Month, 1–12.
    pub month: u32,
    /// Largest sampled power over the lunar day that starts on the 1st of the month (the
    /// noon maximum) \[W\].
    pub noon_max_power_w: f64,
    /// Energy over that lunar day \[Wh\].
    pub lunar_day_energy_wh: f64,
    /// The same per Earth day: lunar-day energy / 29.530589 \[Wh/day\].
    pub daily_energy_wh: f64,
    /// Mean power over that lunar day \[W\].
    pub mean_power_w: f64,
    /// Fraction of that lunar day with the Sun above the horizon.
    pub sunlit_fraction: f64,
}

/// The energy map (seed Fig. 22): for each month of `year` and each latitude in
/// `latitudes_rad`, at longitude `longitude_rad`, one full lunar day (the synodic month,
/// from the model's solar day) starting on the 1st of the month at 00:00 UTC, sampled every
/// `step_s`: the largest power (the noon maximum) and the energy, by the trapezoidal rule.
/// A whole lunar day, not a calendar month, is integrated so that the month-to-month change
/// shows the season (Sun–Moon distance, subsolar latitude) and not how many lunar daytime
/// hours a 28- or 31-day month happens to hold. The subsolar point is computed once per
/// instant and shared by all latitudes.
pub fn energy_map(
    model: &dyn SubsolarModel,
    year: i32,
    latitudes_rad: &[f64],
    longitude_rad: f64,
    panel: &Panel,
    frame: &BodyFrame,
    step_s: f64,
) -> Result<Vec<MapCell>> {
    check("step_s", step_s, Range::Open(0.0, 86_400.0))?;
    for &lat in latitudes_rad {
        check(
            "latitude_rad",
            lat,
            Range::Closed(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2),
        )?;
    }
    let sites: Vec<Site> = latitudes_rad
        .iter()
        .map(|&lat| Site::from_degrees(lat.to_degrees().clamp(-90.0, 90.0), longitude_rad.to_degrees()))
        .collect::<Result<_>>()?;
    crate::limits::within_budget(
        "step_s",
        "Sun samples 12 months × latitudes × solar day / step_s",
        12.0 * sites.len() as f64 * (model.solar_day_s() / step_s).ceil(),
        crate::limits::MAX_MAP_SAMPLES,
    )?;
    let mut cells = Vec::with_capacity(12 * sites.len());
    for month in 1..=12u32 {
        let start = UtcDateTime::new(year, month, 1, 0, 0, 0.0)?.to_tt_seconds();
        let end = start + model.solar_day_s();
        let n = ((end - start) / step_s).ceil() as usize;
        let h = (end - start) / n as f64;
        let subsolar: Vec<_> = (0..=n).map(|i| model.subsolar(start + i as f64 * h)).collect();
        for site in &sites {
            let mut e = 0.0;
            let mut pmax: f64 = 0.0;
            let mut lit = 0usize;
            let mut prev = 0.0;
            for (i, s) in subsolar.iter().enumerate() {
                let sun = sun_at_site(site, s);
                let p = panel.output(frame, &sun).power_w;
                pmax = pmax.max(p);
                if i > 0 {
                    e += 0.5 * (prev + p) * h;
                    if sun.elevation_rad > 0.0 {
                        lit += 1;
                    }
                }
                prev = p;
            }
            cells.push(MapCell {
                latitude_rad: site.latitude_rad(),
                month,
                noon_max_power_w: pmax,
                lunar_day_energy_wh: e / 3600.0,
                daily_energy_wh: e / 3600.0 / (model.solar_day_s() / SECONDS_PER_DAY),
                mean_power_w: e / (end - start),
                sunlit_fraction: lit as f64 / n as f64,
            });
        }
    }
    Ok(cells)
}
