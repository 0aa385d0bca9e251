//! The measurement that would settle a tie.
//!
//! When the verdict is tied (effects within ΔBIC 6 of each other on this record), each candidate
//! experiment — a new record, made with the same rig under one changed condition — is simulated
//! with the verdict's fitted model (every parameter at its fitted value), noise-free, and each
//! tied rival is fitted to it from its own fitted values (all its unknowns free, as a diagnosis
//! of the new record would fit them). With σ² = RSS/n of the verdict's fit as the new record's
//! noise, the experiment is expected to put ΔBIC = n_eff′·ln(1 + RSS_rival/(n′σ²)) between them
//! (n′ its samples, n_eff′ at this record's ratio n_eff/n, its correlation of residuals): the
//! "Asimov" expectation, around which the noise adds a spread of about ±2√ΔBIC.
//!
//! The new record is diagnosed on its own, as this tool diagnoses one record at a time. A joint
//! fit of both records, with the rig's parameters shared, would separate more (a second plate
//! length sets a clock error apart from a hinge at once); that needs a two-record diagnosis,
//! which the project does not have.
//!
//! The candidates, each a change of this record alone:
//! - a larger release (twice the release, at least 60°, at most 80°; not when the release was
//!   already 60° or more),
//! - a record twice as long (same sampling),
//! - twice the frame rate (same duration),
//! - in plate mode, a second plate cut from the same sheet, 1.5 × as long (the same width,
//!   thickness and pivot, so 1.5 × the mass). The effects keep their fitted values, as
//!   properties of the rig (a hinge's stiffness, a clock's error, a bearing's friction); an added
//!   inertia or a pivot offset would in truth change with the plate, which this does not model.
//!
//! The spring and generator of the paper's harvester are not part of the diagnosis model, so
//! "the plate without its spring" is not a candidate.

use serde::Serialize;

use super::{FIT_OPTIONS, par_map};
use crate::fit::lm::LmOptions;
use crate::fit::{Fit, Prepared, Setup, fit_with};
use crate::model::{Effect, Initial, Observable};

/// Optimiser settings of a rival's fit to a simulated experiment (it starts at its own fit;
/// only its RSS is used, so no covariance).
const ADVICE_OPTIONS: LmOptions = LmOptions { max_iter: 12, covariance: false, ..FIT_OPTIONS };

/// A change of the experiment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Experiment {
    /// Release from this angle (degrees, same sign as the record's), from rest.
    LargerRelease { release_deg: f64 },
    /// Record this many times as long, same sampling.
    LongerRecord { factor: f64 },
    /// Sample this many times as often, same duration.
    HigherFrameRate { factor: f64 },
    /// A plate this many times as long (plate mode).
    SecondLength { factor: f64 },
}

impl Experiment {
    /// In words: "a release from 60°", "a record twice as long", …
    pub fn words(&self) -> String {
        match *self {
            Experiment::LargerRelease { release_deg } => format!("a release from {:.0}°", release_deg.abs()),
            Experiment::LongerRecord { factor } => format!("a record {factor:.0} × as long"),
            Experiment::HigherFrameRate { factor } => format!("{factor:.0} × the frame rate"),
            Experiment::SecondLength { factor } => format!("a second plate, {factor:.1} × as long"),
        }
    }

    /// The candidates for a record released from `release_rad` (plate mode: `plate`).
    pub fn candidates(release_rad: f64, plate: bool) -> Vec<Experiment> {
        let mut out = vec![];
        let r = release_rad.abs().to_degrees();
        if r < 60.0 {
            out.push(Experiment::LargerRelease { release_deg: (2.0 * r).clamp(60.0, 80.0) * release_rad.signum() });
        }
        out.push(Experiment::LongerRecord { factor: 2.0 });
        out.push(Experiment::HigherFrameRate { factor: 2.0 });
        if plate {
            out.push(Experiment::SecondLength { factor: 1.5 });
        }
        out
    }

    /// The sample times of the experiment, from those of the record.
    fn times(&self, t: &[f64]) -> Vec<f64> {
        let (t0, n) = (t[0], t.len());
        let span = t[n - 1] - t0;
        let dt = span / (n - 1).max(1) as f64;
        match *self {
            Experiment::LongerRecord { factor } => (0..((n as f64 * factor) as usize)).map(|i| t0 + i as f64 * dt).collect(),
            Experiment::HigherFrameRate { factor } => {
                let m = ((n - 1) as f64 * factor) as usize + 1;
                (0..m).map(|i| t0 + i as f64 * span / (m - 1).max(1) as f64).collect()
            }
            _ => t.to_vec(),
        }
    }

    /// A fitted setup moved to the experiment (release and plate; the effects as fitted).
    pub fn setup(&self, s: &Setup) -> Setup {
        let mut s = s.clone();
        match *self {
            Experiment::LargerRelease { release_deg } => s.init = Initial { phi_rad: release_deg.to_radians(), omega_rad_s: 0.0 },
            Experiment::SecondLength { factor } if s.lumped.is_none() => {
                // The same sheet cut longer: the same width and thickness, so the mass grows too.
                s.params.length_m *= factor;
                s.params.mass_kg *= factor;
            }
            _ => {}
        }
        s
    }
}

/// One piece of advice: what the experiment is expected to put between two tied effects.
#[derive(Clone, Debug, Serialize)]
pub struct Advice {
    /// The experiment in words ("a release from 60°").
    pub experiment: String,
    /// The experiment as data.
    pub change: Experiment,
    /// Expected ΔBIC between the verdict's effect and its tied rivals under it: the smallest, as
    /// it settles the tie only if it separates every one.
    pub delta_bic: f64,
    /// The rival it separates least well.
    pub weakest_against: String,
    /// The expected ΔBIC against each tied rival.
    pub against: Vec<Separation>,
}

/// The expected ΔBIC between the verdict's effect and one rival.
#[derive(Clone, Debug, Serialize)]
pub struct Separation {
    pub effect: Effect,
    pub delta_bic: f64,
}

/// What computing the advice needs, taken from a diagnosis by [`super::diagnose_staged`].
#[derive(Clone, Debug)]
pub struct AdviceJob {
    /// The verdict's effect and its fit.
    pub verdict: (Effect, Fit),
    /// Each tied rival and its fit.
    pub rivals: Vec<(Effect, Fit)>,
    /// Effective samples of the record.
    pub n_eff: f64,
    /// The model discrepancy's variance per sample, rad² ([`super::discrepancy_floor`] / n):
    /// added to the noise the new record's ΔBIC is expected on, as in every score.
    pub floor_per_sample: f64,
    /// Release angle of the record, rad.
    pub release_rad: f64,
}

impl AdviceJob {
    /// The candidate experiments for the record `data` (as fitted), best first (largest
    /// expected ΔBIC; the simulations counted in `data.sims`).
    pub fn run(&self, data: &Prepared) -> Vec<Advice> {
        let (_, a) = &self.verdict;
        let n = data.t_s.len();
        let sigma2 = a.rss / n as f64 + self.floor_per_sample;
        let ratio = (self.n_eff / n as f64).min(1.0);
        let experiments = Experiment::candidates(self.release_rad, a.setup.lumped.is_none());
        let jobs: Vec<(Experiment, usize)> = experiments.iter().flat_map(|&x| (0..self.rivals.len()).map(move |k| (x, k))).collect();
        let out = par_map(&jobs, |&(x, k)| {
            let second = self.simulate(data, x)?;
            let b = &self.rivals[k].1;
            let f = fit_with(&second, &x.setup(&b.setup), &b.free, &ADVICE_OPTIONS).ok()?;
            let n2 = second.t_s.len() as f64;
            let noise2 = n2 * sigma2;
            let n_eff = ratio * n2;
            let dp = b.free.len() as f64 - a.free.len() as f64;
            let dbic = n_eff * ((f.rss + noise2) / noise2).ln() + dp * n_eff.max(2.0).ln();
            Some((x, k, dbic))
        });
        let mut advice: Vec<Advice> = vec![];
        for x in experiments {
            let per: Vec<(usize, f64)> = out.iter().flatten().filter(|o| o.0 == x).map(|o| (o.1, o.2)).collect();
            // Every rival must have been fitted: a failed fit says nothing about the separation.
            if per.len() < self.rivals.len() {
                continue;
            }
            let against: Vec<Separation> = per.iter().map(|&(k, d)| Separation { effect: self.rivals[k].0, delta_bic: d }).collect();
            if let Some(&(k, d)) = per.iter().min_by(|p, q| p.1.total_cmp(&q.1)) {
                advice.push(Advice { experiment: x.words(), change: x, delta_bic: d, weakest_against: self.rivals[k].0.to_string(), against });
            }
        }
        // Best first (ties in the candidates' order), through the one ordering (crate::order).
        let keys: Vec<f64> = advice.iter().map(|a| -a.delta_bic).collect();
        let mut slots: Vec<Option<Advice>> = advice.into_iter().map(Some).collect();
        crate::order::order_by(&keys).into_iter().filter_map(|i| slots[i].take()).collect()
    }

    /// The new record under `x`, noise-free, from the verdict's fitted model.
    fn simulate(&self, data: &Prepared, x: Experiment) -> Option<Prepared> {
        let (_, a) = &self.verdict;
        let t = x.times(&data.t_s);
        let truth = x.setup(&a.setup);
        let samples = data.simulate(&truth, &t, truth.rtol_for(data.rtol, &a.free)).ok()?;
        let mut d = data.clone();
        d.rate_rad_s = if d.observable == Observable::AngularVelocity { samples.omega_rad_s } else { vec![] };
        d.phi_rad = samples.phi_rad;
        d.t_s = t;
        Some(d)
    }
}
