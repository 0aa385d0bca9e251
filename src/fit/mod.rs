//! Fitting the model to a measured record, and comparing the paper's C values with it.
//! (Being written: the types below are the agreed surface.)

use serde::Serialize;

use crate::data::Measurement;
use crate::model::Params;

/// How to compare.
#[derive(Clone, Debug, Default, serde::Deserialize, Serialize)]
#[serde(default)]
pub struct CompareOptions {
    /// Manual alignment: the data time at which the model starts, s; `None`: automatic
    /// (release detected in the data, state at the first sample after it fitted).
    pub t_start_s: Option<f64>,
}

/// One model curve against the data.
#[derive(Clone, Debug, Serialize)]
pub struct Curve {
    /// "C = 0.25", "C = 0.5", "best fit C = 0.41".
    pub label: String,
    /// The interaction coefficient of this curve.
    pub interaction_c: f64,
    /// Data times used, s.
    pub t_s: Vec<f64>,
    /// The model at those times, rad.
    pub model_phi_rad: Vec<f64>,
    /// Data − model, rad.
    pub residual_rad: Vec<f64>,
    /// RMS of the residual, degrees.
    pub rms_deg: f64,
    /// (model period − data period) / data period, percent.
    pub period_error_pct: f64,
    /// Per half-swing: model amplitude − data amplitude, degrees.
    pub amplitude_error_deg: Vec<f64>,
}

/// The result of [`compare`].
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Data time at which the model starts, s.
    pub t_start_s: f64,
    /// Fitted state at that time.
    pub phi0_rad: f64,
    /// Fitted angular velocity at that time, rad/s.
    pub omega0_rad_s: f64,
    /// Best-fit C and its standard uncertainty.
    pub best_c: f64,
    /// Standard uncertainty of `best_c`.
    pub best_c_sigma: f64,
    /// Mean period of the data, s.
    pub data_period_s: f64,
    /// C = 0.25, C = 0.5 and the best fit, in that order.
    pub curves: Vec<Curve>,
    /// Remarks, e.g. "release detected at t = 1.32 s".
    pub notes: Vec<String>,
}

/// Why a fit failed.
#[derive(Clone, Debug, PartialEq)]
pub struct FitError(pub String);

impl std::fmt::Display for FitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FitError {}

/// Compare the model (geometry and fluid from `params`; still air) with C = 0.25, C = 0.5 and a
/// best-fit C against the measured φ(t).
pub fn compare(_m: &Measurement, _params: &Params, _opts: &CompareOptions) -> Result<Comparison, FitError> {
    Err(FitError("comparison is not available yet".into()))
}
