//! The one error type of the design crate.
//!
//! Every message names what was being computed, the offending quantity and the numbers, so
//! that a command-line user can fix the input without reading the code. Modules add variants
//! here as they need them.

use rover_physics::PhysicsError;
use rover_physics::error::{Range, short_num};

/// Errors of the design methods (fitting, calibration, optimization, studies).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// Fewer data points than a fit needs: at least one more than its parameters, so that
    /// one degree of freedom is left for the standard errors.
    #[error(
        "{what}: {points} data points for {params} parameters; at least {} are needed \
         (one more than the parameters, for the standard errors)",
        params + 1
    )]
    TooFewPoints {
        /// The fit.
        what: String,
        /// Points given.
        points: usize,
        /// Parameters fitted.
        params: usize,
    },
    /// The data can't determine the parameters asked for (a single plate width for the
    /// Bekker law, normal stresses all equal, a singular Jacobian).
    #[error("{what}: {reason}")]
    Unidentifiable {
        /// The fit.
        what: String,
        /// Why, with the numbers.
        reason: String,
    },
    /// A data value or a fit input is invalid.
    #[error("{what}: {field} = {}: {reason}", short_num(*.value))]
    BadValue {
        /// The fit or computation.
        what: String,
        /// The quantity, with its unit.
        field: String,
        /// The rejected value.
        value: f64,
        /// What is wrong.
        reason: String,
    },
    /// An iterative solver stopped without converging.
    #[error("{what} did not converge: {reason}")]
    NoConvergence {
        /// The solver and problem.
        what: String,
        /// Why it stopped.
        reason: String,
    },
    /// A parameter is non-finite or outside its valid range.
    #[error("{field} = {} is out of range: valid range is {range}", short_num(*.value))]
    OutOfRange {
        /// Name of the parameter (`sbx_eta`, `pop_size`).
        field: String,
        /// The rejected value.
        value: f64,
        /// The valid range.
        range: Range,
    },
    /// A combination of parameters or inputs is inconsistent.
    #[error("{field}: {reason}")]
    Inconsistent {
        /// Name of the parameter or group of parameters.
        field: String,
        /// What is wrong, with the numbers.
        reason: String,
    },
    /// A physical model rejected a parameter.
    #[error(transparent)]
    Physics(#[from] PhysicsError),
}

impl DesignError {
    /// The key a range or consistency error names (`platform.mass_kg`), if it names one.
    pub fn field(&self) -> Option<&str> {
        match self {
            DesignError::OutOfRange { field, .. }
            | DesignError::Inconsistent { field, .. }
            | DesignError::BadValue { field, .. }
            | DesignError::Physics(PhysicsError::OutOfRange { field, .. })
            | DesignError::Physics(PhysicsError::Inconsistent { field, .. }) => Some(field),
            _ => None,
        }
    }

    /// What is wrong, without the key: the value and the valid range, or the reason.
    pub fn detail(&self) -> String {
        match self {
            DesignError::OutOfRange { value, range, .. }
            | DesignError::Physics(PhysicsError::OutOfRange { value, range, .. }) => {
                format!("{} is out of range: valid range is {range}", short_num(*value))
            }
            DesignError::Inconsistent { reason, .. }
            | DesignError::Physics(PhysicsError::Inconsistent { reason, .. }) => reason.clone(),
            DesignError::BadValue { value, reason, .. } => format!("{}: {reason}", short_num(*value)),
            other => other.to_string(),
        }
    }

    /// The error with its key put inside `table` (`mass_kg` → `platform.mass_kg`,
    /// `slope_deg` with `states[2]` → `states[2].slope_deg`).
    pub fn within(mut self, table: &str) -> DesignError {
        match &mut self {
            DesignError::OutOfRange { field, .. }
            | DesignError::Inconsistent { field, .. }
            | DesignError::BadValue { field, .. }
            | DesignError::Physics(PhysicsError::OutOfRange { field, .. })
            | DesignError::Physics(PhysicsError::Inconsistent { field, .. }) => *field = format!("{table}.{field}"),
            _ => {}
        }
        self
    }
}

/// Result alias of the design crate.
pub type Result<T> = std::result::Result<T, DesignError>;

/// Check that `value` is finite and lies in `range`; return it.
pub fn check(field: &str, value: f64, range: Range) -> Result<f64> {
    if value.is_finite() && range.contains(value) {
        Ok(value)
    } else {
        Err(DesignError::OutOfRange {
            field: field.to_string(),
            value,
            range,
        })
    }
}
