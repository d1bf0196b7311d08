//! Sine, cosine and versine of one angle in one call, for the quadrature nodes of the wheel
//! model.
//!
//! The kernels are fdlibm's `__kernel_sin` and `__kernel_cos` (Sun Microsystems, 1993; the
//! same polynomials as glibc's and musl's `sin` and `cos` on |x| ≤ π/4), with the reduction
//! x = ±(π/2 − t) by a two-part π/2 for π/4 < |x| ≤ 3π/4. Within that range no further
//! reduction is needed, so the call costs a few multiplications and no table; outside it
//! falls back to the standard library. The results agree with `f64::sin_cos` within an ulp.
//!
//! The versine 1 − cos x comes out of the cosine kernel before the 1 is added back, so it
//! keeps its full relative precision for small angles, where 1 − cos x computed from cos x
//! loses it: at x = 10⁻⁴, 1 − cos x ≈ 5·10⁻⁹ keeps only eight digits. The wheel model's
//! local sinkage r (cos θ − cos θf) = r (vers θf − vers θ) needs it on a large wheel.

// The constants digit for digit as fdlibm prints them (each rounds to the double it means).
#![allow(clippy::excessive_precision)]

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// π/2 as the sum of two doubles.
const PIO2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PIO2_LO: f64 = 6.123_233_995_736_766_035_87e-17;

/// sin(x + y) for |x| ≤ π/4 and |y| ≤ ulp(x)/2 (fdlibm's `__kernel_sin`).
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let v = z * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// (cos(x + y), 1 − cos(x + y)) for |x| ≤ π/4 (fdlibm's `__kernel_cos`, with the versine
/// taken before the 1 is added).
#[inline(always)]
fn kernel_cos_vers(x: f64, y: f64) -> (f64, f64) {
    let z = x * x;
    let r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let cos = w + (((1.0 - w) - hz) + (z * r - x * y));
    (cos, hz - (z * r - x * y))
}

/// (sin x, cos x, 1 − cos x). Within an ulp of `f64::sin_cos` for every x; the versine to a
/// few ulps of its own size for |x| ≤ 3π/4 (and as 1 − cos x beyond).
#[inline(always)]
pub fn sin_cos_vers(x: f64) -> (f64, f64, f64) {
    let a = x.abs();
    if a <= std::f64::consts::FRAC_PI_4 {
        let (c, v) = kernel_cos_vers(x, 0.0);
        (kernel_sin(x, 0.0), c, v)
    } else if a <= 3.0 * std::f64::consts::FRAC_PI_4 {
        // |x| = π/2 − t: PIO2_HI − a is exact (Sterbenz), t = hi + lo to twice the precision.
        let hi = PIO2_HI - a;
        let t = hi + PIO2_LO;
        let lo = PIO2_LO - (t - hi);
        let (s, _) = kernel_cos_vers(t, lo);
        let c = kernel_sin(t, lo);
        (s.copysign(x), c, 1.0 - c)
    } else {
        let (s, c) = x.sin_cos();
        (s, c, 1.0 - c)
    }
}

#[cfg(test)]
mod tests {
    use super::sin_cos_vers;

    /// |a − b| in units of the spacing of doubles at b (at least the smallest normal).
    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (b.abs().max(f64::MIN_POSITIVE) * f64::EPSILON)
    }

    #[test]
    fn agrees_with_the_standard_library_within_an_ulp() {
        let n = 200_001;
        let mut worst = 0.0f64;
        for i in 0..n {
            let x = -4.0 + 8.0 * i as f64 / (n - 1) as f64;
            let (s, c, _) = sin_cos_vers(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max(ulps(s, s0)).max(ulps(c, c0));
        }
        // Both are within half an ulp or so of the true value.
        assert!(worst <= 1.0, "worst {worst} ulp");
        for x in [
            0.0,
            -0.0,
            1e-300,
            1e-8,
            std::f64::consts::FRAC_PI_4,
            std::f64::consts::FRAC_PI_2,
        ] {
            let (s, c, _) = sin_cos_vers(x);
            assert!(ulps(s, x.sin()) <= 1.0 && ulps(c, x.cos()) <= 1.0, "{x}");
        }
        assert_eq!(sin_cos_vers(0.0), (0.0, 1.0, 0.0));
    }

    #[test]
    fn the_versine_keeps_its_precision_at_small_angles() {
        // 2 sin²(x/2) is the versine without cancellation.
        for x in [1e-9, 3e-7, 1e-5, 4.5e-5, 1e-3, 0.1, 0.5, 0.78, 1.0, 1.5, -1e-5, -0.3] {
            let (_, _, v) = sin_cos_vers(x);
            let exact = 2.0 * (0.5 * x).sin().powi(2);
            assert!(ulps(v, exact) <= 4.0, "{x}: {v} vs {exact}");
        }
    }
}
