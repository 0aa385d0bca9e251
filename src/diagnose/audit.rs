//! The diagnosis' fits checked against multiple shooting (issue 14 §1).
//!
//! The diagnosis fits every hypothesis by single shooting from the baseline, through growing
//! windows where the phase is at stake ([`crate::fit::robust`]). Multiple shooting
//! ([`crate::fit::shooting`]) cannot lose the phase: each segment of 1.5 periods starts from the
//! state the data show there. So for each hypothesis the diagnosis fitted, this fits it again by
//! multiple shooting from the baseline's values with the hypothesis' effects at neutral (not from
//! the diagnosis' own solution), and compares the two optima on the weighing's scale: ΔBIC units,
//! n_eff · ln(RSS_diagnosis / RSS_shooting), with n_eff the best fit's effective sample count
//! ([`super::effective_n`]). A hypothesis the growing windows left in a worse minimum shows as a
//! gain above 2 (a ΔBIC that could change its weight); below that the two are the same optimum.
//!
//! Run with `pendulum diagnose FILE --audit-shooting` (natively; the page does not run it).

use serde::Serialize;

use super::{DiagnoseOptions, Diagnoser, Hypothesis, effective_n};
use crate::data::Measurement;
use crate::fit::robust::phase_check;
use crate::fit::shooting::fit_shooting;
use crate::fit::{Fit, FitError, Free};
use crate::model::Params;
use crate::par::par_map;

/// A gain below this (ΔBIC units) is the same optimum.
pub const SAME_OPTIMUM_DBIC: f64 = 2.0;
/// A hypothesis whose multiple-shooting optimum is more than this (ΔBIC units) behind the best
/// fit of the diagnosis cannot weigh in the verdict, whichever optimum it is given (§3's rule
/// for dropping a pair), so a gain there is reported but is not a miss.
pub const IN_REACH_DBIC: f64 = 10.0;

/// One hypothesis, fitted both ways.
#[derive(Clone, Debug, Serialize)]
pub struct AuditRow {
    pub hypothesis: Hypothesis,
    /// The diagnosis' fit: its RSS (rad², or (rad/s)² for a rate record) and whether it holds
    /// the phase over the whole record.
    pub rss_diagnosis: f64,
    pub phase_locked_diagnosis: bool,
    /// The multiple-shooting fit, or why it could not be run.
    pub shooting: Result<ShotRow, String>,
}

/// A multiple-shooting fit of one hypothesis.
#[derive(Clone, Debug, Serialize)]
pub struct ShotRow {
    pub rss: f64,
    pub phase_locked: bool,
    pub segments: usize,
    /// The joint fit ended on a tolerance (else on its iteration limit: its optimum may be short).
    pub converged: bool,
    /// n_eff · ln(RSS_diagnosis / RSS_shooting): how much better multiple shooting did, ΔBIC
    /// units (negative: the diagnosis' optimum is the better one).
    pub gain_dbic: f64,
    /// n_eff · ln(RSS / RSS of the diagnosis' best fit): how far behind the best it is.
    pub behind_best_dbic: f64,
}

impl ShotRow {
    /// An optimum the diagnosis missed that could change the weighing: better than the
    /// diagnosis' by more than [`SAME_OPTIMUM_DBIC`], within [`IN_REACH_DBIC`] of its best.
    pub fn missed(&self) -> bool {
        self.gain_dbic > SAME_OPTIMUM_DBIC && self.behind_best_dbic < IN_REACH_DBIC
    }
}

/// Every hypothesis of a diagnosis fitted both ways.
#[derive(Clone, Debug, Serialize)]
pub struct Audit {
    pub n_eff: f64,
    pub rows: Vec<AuditRow>,
}

impl Audit {
    /// The rows where multiple shooting found a better optimum than the diagnosis.
    pub fn missed(&self) -> Vec<&AuditRow> {
        self.rows.iter().filter(|r| matches!(&r.shooting, Ok(s) if s.missed())).collect()
    }

    /// A table for the terminal.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "Multiple-shooting audit (n_eff {:.0}): a gain above {SAME_OPTIMUM_DBIC} ΔBIC within {IN_REACH_DBIC} of the best fit is an optimum the diagnosis missed (*); ~ a joint fit stopped by its iteration limit\n",
            self.n_eff
        );
        s += &format!(
            "{:<38} {:>11} {:>5} {:>11} {:>5} {:>5} {:>9} {:>9}\n",
            "hypothesis", "RSS diag.", "phase", "RSS shoot.", "phase", "segs", "gain ΔBIC", "behind"
        );
        for r in &self.rows {
            let lock = |b: bool| if b { "held" } else { "lost" };
            match &r.shooting {
                Ok(m) => {
                    s += &format!(
                        "{:<38} {:>11.4e} {:>5} {:>11.4e} {:>5} {:>4}{:1} {:>9.2} {:>9.1}{}\n",
                        r.hypothesis.to_string(),
                        r.rss_diagnosis,
                        lock(r.phase_locked_diagnosis),
                        m.rss,
                        lock(m.phase_locked),
                        m.segments,
                        if m.converged { "" } else { "~" },
                        m.gain_dbic,
                        m.behind_best_dbic,
                        if m.missed() { " *" } else { "" }
                    )
                }
                Err(e) => s += &format!("{:<38} {:>11.4e} {:>5}  not run: {e}\n", r.hypothesis.to_string(), r.rss_diagnosis, lock(r.phase_locked_diagnosis)),
            }
        }
        let missed = self.missed();
        s += &if missed.is_empty() {
            "Every hypothesis the diagnosis fitted is at the optimum multiple shooting reaches.\n".to_string()
        } else {
            format!("{} hypotheses left short of the multiple-shooting optimum.\n", missed.len())
        };
        s
    }
}

/// Diagnose `m` up to the fitted hypotheses and fit each of them again by multiple shooting.
pub fn shooting_audit(m: &Measurement, params: &Params, opts: &DiagnoseOptions) -> Result<Audit, FitError> {
    let mut d = Diagnoser::new(m, params, &DiagnoseOptions { no_forecast: true, ..opts.clone() })?;
    d.run_rounds()?;
    let (b, fitted) = d.fitted().ok_or_else(|| FitError("no hypothesis was fitted".into()))?;
    let mut jobs: Vec<(Hypothesis, &Fit)> = vec![(Hypothesis::None, &b.base)];
    jobs.extend(fitted);
    let best = jobs.iter().map(|j| j.1).min_by(|a, c| a.rss.total_cmp(&c.rss)).unwrap_or(&b.base);
    let n_eff = effective_n(&best.residual_rad);
    let data = &b.data;
    let rows = par_map(&jobs, |&(h, f)| {
        let mut s = b.base.setup.clone();
        let mut free = b.free.clone();
        for e in h.effects() {
            s.set(Free::Effect(e), e.info().neutral);
            free.push(Free::Effect(e));
        }
        let shooting = fit_shooting(data, &s, &free, b.period, &super::FIT_OPTIONS).map_err(|e| e.0).map(|shot| ShotRow {
            rss: shot.fit.rss,
            phase_locked: phase_check(data, &shot.fit.model_observed, b.period).passed,
            segments: shot.segments,
            converged: shot.converged,
            gain_dbic: n_eff * (f.rss / shot.fit.rss).ln(),
            behind_best_dbic: n_eff * (shot.fit.rss / best.rss).ln(),
        });
        AuditRow { hypothesis: h, rss_diagnosis: f.rss, phase_locked_diagnosis: phase_check(data, &f.model_observed, b.period).passed, shooting }
    });
    Ok(Audit { n_eff, rows })
}
