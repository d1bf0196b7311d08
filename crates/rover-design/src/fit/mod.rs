//! Soil parameter fitting to bevameter and shear tests (docs/model.md §2, seed §2.2).
//!
//! - [`fit_lumped`]: (keq, n) of σ = keq zⁿ, from one plate (or several, pooled);
//! - [`fit_bekker`]: (kc, kφ, n) of σ = (kc/b + kφ) zⁿ, from two or more plate widths;
//! - [`fit_reece`]: (k'c, k'φ, n) of σ = (c k'c + γ b k'φ)(z/b)ⁿ, given c and γ, from two
//!   or more plate widths;
//! - [`fit_mohr_coulomb`]: (c, φ) of τmax = c + σ tan φ, by linear least squares;
//! - [`fit_janosi_hanamoto`]: K of τ = τmax (1 − e^(−j/K)), with one τmax per curve.
//!
//! Nonlinear fits use Levenberg–Marquardt (`levenberg-marquardt` crate) on unweighted
//! residuals in the measured quantity (pressure or shear stress), which is the maximum
//! likelihood estimate under additive Gaussian noise of constant variance. Positive
//! parameters are fitted through a log transform; Bekker kc, which a least-squares fit over
//! several plates may legitimately make negative (docs/model.md §2), is not. Each fit returns a
//! [`FitReport`]: values with standard errors from the Jacobian at the solution, RMSE, R²
//! and the number of points. See `docs/fitting.md`.

pub(crate) mod lm;
mod pressure_sinkage;
mod shear;

pub use pressure_sinkage::{PlatePoint, PressureSinkageFit, fit_bekker, fit_lumped, fit_reece, plate_widths};
pub use shear::{
    JanosiFit, MohrCoulombFit, ShearCurve, ShearCurvePoint, ShearPeakPoint, fit_janosi_hanamoto, fit_mohr_coulomb,
};

use nalgebra::DMatrix;

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedParam {
    /// Name, as in the soil file (`keq`, `kc`, `cohesion_pa`, ...).
    pub name: String,
    /// Unit of the value and of its standard error.
    pub unit: String,
    /// Fitted value.
    pub value: f64,
    /// Standard error from the Jacobian at the solution (delta method through the
    /// transform).
    pub std_error: f64,
}

/// Goodness of fit and the fitted values of one fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport {
    /// What was fitted, such as `pressure-sinkage (bekker)`.
    pub what: String,
    /// The fitted parameters with their standard errors.
    pub params: Vec<FittedParam>,
    /// Number of data points n.
    pub n_points: usize,
    /// Degrees of freedom n − p.
    pub dof: usize,
    /// Root-mean-square residual √(Σr²/n), in the unit of the measured quantity.
    pub rmse: f64,
    /// Residual standard error s = √(Σr²/(n − p)).
    pub residual_std_error: f64,
    /// Coefficient of determination 1 − Σr² / Σ(y − ȳ)².
    pub r_squared: f64,
    /// Residual evaluations the solver used (0 for a linear fit).
    pub evaluations: usize,
    /// Correlation matrix of the parameter estimates, in the order of `params`.
    pub correlation: DMatrix<f64>,
    /// Remarks, such as a parameter fixed at a bound.
    pub notes: Vec<String>,
}

impl FitReport {
    pub(crate) fn new(
        what: &str,
        params: Vec<FittedParam>,
        y: &[f64],
        ssr: f64,
        evaluations: usize,
        correlation: DMatrix<f64>,
    ) -> FitReport {
        let n = y.len();
        let dof = n - params.len();
        let mean = y.iter().sum::<f64>() / n as f64;
        let sst: f64 = y.iter().map(|v| (v - mean) * (v - mean)).sum();
        FitReport {
            what: what.into(),
            params,
            n_points: n,
            dof,
            rmse: (ssr / n as f64).sqrt(),
            residual_std_error: (ssr / dof as f64).sqrt(),
            // With all y equal R² is undefined; 0 says the model explains no variation.
            r_squared: if sst > 0.0 { 1.0 - ssr / sst } else { 0.0 },
            evaluations,
            correlation,
            notes: Vec::new(),
        }
    }

    /// The fitted parameter of that name.
    pub fn param(&self, name: &str) -> Option<&FittedParam> {
        self.params.iter().find(|p| p.name == name)
    }
}
