//! The one error type of the physics crate.
//!
//! Every message names the offending field, its value and the valid range, so that a
//! command-line user can fix the input without reading the code.

use std::fmt;

/// A valid range, printed in interval notation in error messages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// `(lo, hi)`, both ends excluded.
    Open(f64, f64),
    /// `[lo, hi]`, both ends included.
    Closed(f64, f64),
    /// `(lo, hi]`.
    OpenClosed(f64, f64),
    /// `[lo, hi)`.
    ClosedOpen(f64, f64),
}

impl Range {
    /// Whether `v` lies in the range (NaN never does).
    pub fn contains(self, v: f64) -> bool {
        match self {
            Range::Open(lo, hi) => v > lo && v < hi,
            Range::Closed(lo, hi) => v >= lo && v <= hi,
            Range::OpenClosed(lo, hi) => v > lo && v <= hi,
            Range::ClosedOpen(lo, hi) => v >= lo && v < hi,
        }
    }
}

fn bound(v: f64) -> String {
    short_num(v)
}

/// A number for a message: the shortest round-trip form from 10⁻⁴ to 10⁴ (0.1, 42, 0.001),
/// scientific notation otherwise (1e300, not 301 digits; 1.5e-12; 1.5e6), `inf`, `-inf`
/// and `NaN` as such.
pub fn short_num(v: f64) -> String {
    if v == f64::INFINITY {
        "inf".to_string()
    } else if v == f64::NEG_INFINITY {
        "-inf".to_string()
    } else if v.is_nan() {
        "NaN".to_string()
    } else if v == 0.0 || (1e-4..1e4).contains(&v.abs()) {
        let s = format!("{v}");
        if s.len() <= 20 { s } else { format!("{v:e}") }
    } else {
        format!("{v:e}")
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Range::Open(lo, hi) => write!(f, "({}, {})", bound(lo), bound(hi)),
            Range::Closed(lo, hi) => write!(f, "[{}, {}]", bound(lo), bound(hi)),
            Range::OpenClosed(lo, hi) => write!(f, "({}, {}]", bound(lo), bound(hi)),
            Range::ClosedOpen(lo, hi) => write!(f, "[{}, {})", bound(lo), bound(hi)),
        }
    }
}

/// Errors of the physical models.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PhysicsError {
    /// A parameter is non-finite or outside its valid range.
    #[error("{field} = {} is out of range: valid range is {range}", short_num(*.value))]
    OutOfRange {
        /// Name of the parameter, with its unit (`radius_m`).
        field: String,
        /// The rejected value.
        value: f64,
        /// The valid range.
        range: Range,
    },
    /// A combination of parameters is inconsistent.
    #[error("{field}: {reason}")]
    Inconsistent {
        /// Name of the parameter or group of parameters.
        field: String,
        /// What is wrong, with the numbers.
        reason: String,
    },
    /// The wheel can't carry the load: the equilibrium sinkage would exceed the wheel's
    /// outer radius.
    #[error(
        "wheel is buried: a load of {load_n} N needs more sinkage than the outer radius {radius_m} m; \
         the most this wheel carries on this soil at this slip is {max_load_n:.4} N"
    )]
    Buried {
        /// The load asked for \[N\].
        load_n: f64,
        /// The outer radius, the largest admissible sinkage \[m\].
        radius_m: f64,
        /// Normal force at a sinkage equal to the outer radius \[N\].
        max_load_n: f64,
    },
    /// A simulated state stopped being finite (NaN or ±inf): the run stops there.
    #[error("simulation stopped at t = {} s: the {quantity} of the {body} is {}", short_num(*.t_s), short_num(*.value))]
    NonFinite {
        /// Simulated time of the step \[s\].
        t_s: f64,
        /// The body (`chassis`, `wheel 3`, `suspension link 1`).
        body: String,
        /// The quantity, with its unit (`angular velocity [rad/s]`).
        quantity: String,
        /// The non-finite value.
        value: f64,
    },
    /// An iterative solver did not converge.
    #[error("{what} did not converge in {iterations} iterations (residual {})", short_num(*.residual))]
    NoConvergence {
        /// Which solver.
        what: String,
        /// Iterations made.
        iterations: usize,
        /// The last residual.
        residual: f64,
    },
}

/// Result alias of the physics crate.
pub type Result<T> = std::result::Result<T, PhysicsError>;

/// Check that `value` is finite and lies in `range`; return it.
pub fn check(field: &str, value: f64, range: Range) -> Result<f64> {
    if value.is_finite() && range.contains(value) {
        Ok(value)
    } else {
        Err(PhysicsError::OutOfRange {
            field: field.to_string(),
            value,
            range,
        })
    }
}

/// Check that `value` is finite and strictly positive.
pub fn positive(field: &str, value: f64) -> Result<f64> {
    check(field, value, Range::Open(0.0, f64::INFINITY))
}

/// Check that `value` is finite and non-negative.
pub fn non_negative(field: &str, value: f64) -> Result<f64> {
    check(field, value, Range::ClosedOpen(0.0, f64::INFINITY))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue G: a value like 1e300 printed as 301 digits.
    #[test]
    fn regression_g_huge_values_print_in_short_scientific_notation() {
        let e = positive("radius_m", -1e300).unwrap_err().to_string();
        assert_eq!(e, "radius_m = -1e300 is out of range: valid range is (0, inf)");
        assert_eq!(short_num(0.1), "0.1");
        assert_eq!(short_num(1.5e-12), "1.5e-12");
        assert_eq!(short_num(123456.0), "1.23456e5");
        assert_eq!(short_num(9999.5), "9999.5");
        assert_eq!(short_num(f64::NAN), "NaN");
        assert!(short_num(f64::MAX).len() < 30);
    }

    #[test]
    fn message_names_field_value_and_range() {
        let e = positive("radius_m", -0.1).unwrap_err().to_string();
        assert!(e.contains("radius_m"), "{e}");
        assert!(e.contains("-0.1"), "{e}");
        assert!(e.contains("(0, inf)"), "{e}");
    }

    #[test]
    fn nan_is_never_in_range() {
        assert!(check("x", f64::NAN, Range::Closed(f64::NEG_INFINITY, f64::INFINITY)).is_err());
        assert!(non_negative("x", f64::INFINITY).is_err());
    }
}
