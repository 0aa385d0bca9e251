//! The damping law the data demand: each loss term's share of the amplitude lost per half-swing,
//! from a fitted model and from the decrement regression, side by side; and a pendulum that comes
//! to rest off its centre, read as evidence of dry friction.
//!
//! Per half-swing at amplitude A (small-damping, small-angle forms; the regression in
//! [`super::gap::damping_evidence`] reads its coefficients the same way, so the two agree when
//! the model is right):
//! - quadratic drag, φ̈ ∋ −k·φ̇|φ̇|: ΔA = (4/3)·k·A² (the paper's drag; in plate mode
//!   k = 3ρB L²(1 + C)/(4m), in lumped mode k is fitted directly);
//! - Coulomb friction τ_f: ΔA = 2τ_f/K with K = m·g·L/2 (the work τ_f·2A against the energy ½KA²);
//! - viscous damping β: ΔA = π·β·A/(2Jω).

use serde::{Serialize, Serializer};

use super::Hypothesis;
use super::gap::basis_fit;
use crate::fit::{Prepared, Setup, half_swings, median};
use crate::trig;

/// A damping law of the loss budget, serialised as its name (`quadratic_drag`, …).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LossLaw {
    /// The paper's drag, k·φ̇|φ̇|: a loss per half-swing ∝ A².
    QuadraticDrag,
    /// Dry friction at the pivot, τ_f: a constant loss.
    CoulombFriction,
    /// Viscous damping β·φ̇: a loss ∝ A.
    ViscousDamping,
}

impl LossLaw {
    /// In the budget's order (the model's terms of `loss_budget`).
    pub const ALL: [LossLaw; 3] = [LossLaw::QuadraticDrag, LossLaw::CoulombFriction, LossLaw::ViscousDamping];

    /// Its name: `quadratic_drag`, `coulomb_friction`, `viscous_damping`.
    pub fn name(self) -> &'static str {
        match self {
            LossLaw::QuadraticDrag => "quadratic_drag",
            LossLaw::CoulombFriction => "coulomb_friction",
            LossLaw::ViscousDamping => "viscous_damping",
        }
    }

    /// In words: `quadratic drag`, …
    pub fn words(self) -> &'static str {
        match self {
            LossLaw::QuadraticDrag => "quadratic drag",
            LossLaw::CoulombFriction => "coulomb friction",
            LossLaw::ViscousDamping => "viscous damping",
        }
    }

    /// The symbol of its coefficient: `k` (1/rad), `τ_f` (N·m), `β` (N·m·s/rad).
    pub fn symbol(self) -> &'static str {
        match self {
            LossLaw::QuadraticDrag => "k",
            LossLaw::CoulombFriction => "τ_f",
            LossLaw::ViscousDamping => "β",
        }
    }

    /// The SI unit of its coefficient.
    pub fn si_unit(self) -> &'static str {
        match self {
            LossLaw::QuadraticDrag => "1/rad",
            LossLaw::CoulombFriction => "N·m",
            LossLaw::ViscousDamping => "N·m·s/rad",
        }
    }
}

/// One loss term.
#[derive(Clone, Debug, Serialize)]
pub struct LossTerm {
    pub term: LossLaw,
    /// Loss per half-swing at the reference amplitude predicted by the fitted model, degrees.
    pub model_deg: f64,
    /// The same from the decrement regression, degrees (NaN when it could not be regressed).
    pub regression_deg: f64,
    /// Standard error of `regression_deg`, degrees.
    pub regression_sigma_deg: f64,
    /// The model's share of the total loss at the reference amplitude, percent.
    pub share_pct: f64,
    /// The model's coefficient in SI.
    pub si_value: f64,
    /// Its unit (`1/rad` for the drag factor k, `N·m`, `N·m·s/rad`).
    pub si_unit: &'static str,
    /// True when model and regression agree (within 2σ of the regression plus 25 % or 0.05°).
    pub agrees: bool,
}

/// Loss per half-swing, term by term.
#[derive(Clone, Debug, Serialize)]
pub struct LossBudget {
    /// The fit whose terms are shown: the verdict's hypothesis, or [`Hypothesis::None`] for the
    /// baseline (serialised as `baseline`, or the hypothesis' JSON string).
    #[serde(serialize_with = "budget_model")]
    pub model: Hypothesis,
    /// The reference amplitude: the median amplitude of the decrements regressed, degrees.
    pub amplitude_deg: f64,
    /// The terms, largest model share first.
    pub terms: Vec<LossTerm>,
    /// The term with the largest model share.
    pub dominant: LossLaw,
    /// True when every term agrees with the regression.
    pub agrees: bool,
    /// The budget in words.
    pub summary: String,
}

/// The drag factor k (1/rad) of a fitted setup: fitted directly in lumped mode; from C and the
/// geometry in plate mode.
pub fn drag_factor(setup: &Setup) -> f64 {
    if let Some((_, k)) = setup.lumped {
        return k;
    }
    let p = &setup.params;
    3.0 * p.density_kg_m3 * p.width_m * p.length_m.powi(2) * (1.0 + p.interaction_c) / (4.0 * p.mass_kg)
}

/// The reference amplitude of a record: the median of its half peak-to-peak swings above the
/// noise (the amplitudes the decrement regression works on), rad.
pub fn reference_amplitude(data: &Prepared) -> f64 {
    let centre = median(&data.phi_rad);
    let band = (3.0 * data.noise_rad).max(1e-4);
    let sw = half_swings(&data.t_s, &data.phi_rad, centre, band);
    let amps: Vec<f64> = sw.windows(2).map(|w| 0.5 * (w[0].peak_rad - w[1].peak_rad).abs()).filter(|a| *a > 3.0 * band).collect();
    if amps.is_empty() { sw.first().map(|s| s.peak_rad.abs()).unwrap_or(0.0) } else { median(&amps) }
}

/// The loss budget of `setup` (a fitted model, labelled `model`) against the decrement regression
/// with the model's own terms over `decrements` (Ā, ΔA), at the amplitude `amp` (rad, see
/// [`reference_amplitude`]).
pub fn loss_budget(model: Hypothesis, setup: &Setup, amp: f64, decrements: (&[f64], &[f64])) -> LossBudget {
    let (xs, ys) = decrements;
    let k = drag_factor(setup);
    let kg = setup.gravity_stiffness() + setup.params.effects.hinge_stiffness_nm_per_rad + setup.params.spring_nm_per_rad;
    let j = setup.params.inertia_kgm2();
    let omega = (kg / j).sqrt();
    let tau = setup.params.effects.coulomb_friction_nm;
    let beta = setup.params.effects.viscous_damping_nms;
    let model_rad = [4.0 / 3.0 * k * amp * amp, 2.0 * tau / kg, std::f64::consts::PI * beta * amp / (2.0 * j * omega)];
    // The regression with the model's own terms (a three-term regression over a narrow range
    // of amplitudes trades its terms against each other; the model's terms are what it claims).
    let basis: [fn(f64) -> f64; 3] = [|a| a * a, |_| 1.0, |a| a];
    let present: Vec<usize> = (0..3).filter(|&i| i == 0 || model_rad[i] > 0.0).collect();
    let (mut reg, mut reg_sigma) = ([f64::NAN; 3], [f64::NAN; 3]);
    let chosen: Vec<fn(f64) -> f64> = present.iter().map(|&i| basis[i]).collect();
    if let Some((c, sg)) = basis_fit(xs, ys, &chosen) {
        for (j, &i) in present.iter().enumerate() {
            reg[i] = c[j] * basis[i](amp);
            reg_sigma[i] = sg[j] * basis[i](amp);
        }
    }
    let si = [k, tau, beta];
    let total: f64 = model_rad.iter().sum();
    let terms: Vec<LossTerm> = (0..3)
        .map(|i| {
            let (m, r, s) = (model_rad[i].to_degrees(), reg[i].to_degrees(), reg_sigma[i].to_degrees());
            let agrees = if r.is_finite() { (m - r).abs() <= 2.0 * s + (0.25 * m.abs().max(r.abs())).max(0.05) } else { m.abs() < 0.05 };
            LossTerm {
                term: LossLaw::ALL[i],
                model_deg: m,
                regression_deg: r,
                regression_sigma_deg: s,
                share_pct: if total > 0.0 { 100.0 * model_rad[i] / total } else { f64::NAN },
                si_value: si[i],
                si_unit: LossLaw::ALL[i].si_unit(),
                agrees,
            }
        })
        .collect();
    // Largest first (ties in the budget's order), through the one ordering (crate::order).
    let keys: Vec<f64> = terms.iter().map(|t| -t.model_deg).collect();
    let mut slots: Vec<Option<LossTerm>> = terms.into_iter().map(Some).collect();
    let terms: Vec<LossTerm> = crate::order::order_by(&keys).into_iter().filter_map(|i| slots[i].take()).collect();
    let dominant = terms[0].term;
    let agrees = terms.iter().all(|t| t.agrees);
    let words: Vec<String> = terms
        .iter()
        .filter(|t| t.model_deg > 0.0)
        .map(|t| {
            let reg =
                if t.regression_deg.is_finite() { format!(", regression {:.3}° ± {:.3}°", t.regression_deg, t.regression_sigma_deg) } else { String::new() };
            format!("{} {:.3}° ({:.0} %; {:.3e} {}{reg})", t.term.words(), t.model_deg, t.share_pct, t.si_value, t.si_unit)
        })
        .collect();
    let disagree: Vec<&str> = terms.iter().filter(|t| !t.agrees).map(|t| t.term.words()).collect();
    let mut summary = format!(
        "loss per half-swing at {:.1}° ({}): {}; {} dominates",
        amp.to_degrees(),
        model_name(model),
        if words.is_empty() { "none".to_string() } else { words.join(", ") },
        dominant.words()
    );
    if terms.iter().all(|t| !t.regression_deg.is_finite()) {
        summary.push_str("; too few swings for the regression to check it");
    } else if disagree.is_empty() {
        summary.push_str("; the decrement regression agrees term by term");
        // A term the regression leaves within 2σ of zero is consistent with the model's, not a
        // confirmation of it: said so.
        let unresolved: Vec<&str> = terms
            .iter()
            .filter(|t| t.model_deg > 0.0 && t.regression_deg.is_finite() && !super::gap::resolved(t.regression_deg, t.regression_sigma_deg))
            .map(|t| t.term.words())
            .collect();
        if !unresolved.is_empty() {
            summary.push_str(&format!(", but does not resolve the {} (within 2σ of zero)", unresolved.join(" or the ")));
        }
    } else {
        summary.push_str(&format!("; the decrement regression disagrees on {}", disagree.join(", ")));
    }
    LossBudget { model, amplitude_deg: amp.to_degrees(), terms, dominant, agrees, summary }
}

/// The fit's JSON name: `baseline` for [`Hypothesis::None`], else the hypothesis' string.
fn model_name(h: Hypothesis) -> String {
    match h {
        Hypothesis::None => "baseline".into(),
        h => h.to_string(),
    }
}

fn budget_model<S: Serializer>(h: &Hypothesis, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&model_name(*h))
}

impl LossBudget {
    /// The fit's name in words: `baseline`, or its effects' labels (`viscous damping β + hinge
    /// stiffness k_h`).
    pub fn fit_words(&self) -> String {
        match self.model {
            Hypothesis::None => "baseline".into(),
            h => h.effects().map(|e| e.info().label).collect::<Vec<_>>().join(" + "),
        }
    }
}

/// A pendulum at rest after its last swing.
#[derive(Clone, Debug, Serialize)]
pub struct RestAtEnd {
    /// Data time from which it stays still, s.
    pub from_t_s: f64,
    /// How long it rests, s.
    pub duration_s: f64,
    /// Rest angle relative to the centre of the last swings, degrees.
    pub offset_deg: f64,
    /// Standard error of that centre, degrees.
    pub offset_sigma_deg: f64,
    /// Smallest friction torque that holds the pendulum there, τ ≥ K·|sin(offset)|, N·m.
    pub min_friction_nm: f64,
    /// True when the offset is significant (a dry-friction sign).
    pub off_centre: bool,
    /// In words.
    pub summary: String,
}

/// The rest segment at the end of the record, if the pendulum stops for at least half a period
/// (and 10 samples) within a band of 6σ (at least 0.2°). `period_s` is the data's period.
pub fn rest_at_end(data: &Prepared, setup: &Setup, period_s: f64) -> Option<RestAtEnd> {
    let n = data.t_s.len();
    if n < 30 || !period_s.is_finite() {
        return None;
    }
    let band = (6.0 * data.noise_rad).max(0.2f64.to_radians());
    let last = median(&data.phi_rad[n.saturating_sub(10)..]);
    let mut i = n;
    while i > 0 && (data.phi_rad[i - 1] - last).abs() <= band {
        i -= 1;
    }
    let duration = data.t_s[n - 1] - data.t_s[i.min(n - 1)];
    if n - i < 10 || duration < 0.5 * period_s || i < 20 {
        return None;
    }
    // The centre of the last few swings before the rest.
    let sband = (3.0 * data.noise_rad).max(1e-4);
    let c_all = median(&data.phi_rad[..i]);
    let sw = half_swings(&data.t_s[..i], &data.phi_rad[..i], c_all, sband);
    let peaks: Vec<f64> = sw.iter().rev().take(6).map(|s| s.peak_rad + c_all).collect();
    if peaks.len() < 2 {
        return None;
    }
    // Midpoints of consecutive extrema (offset-free centres).
    let mids: Vec<f64> = peaks.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let centre = mids.iter().sum::<f64>() / mids.len() as f64;
    let se = if mids.len() > 1 {
        (mids.iter().map(|m| (m - centre).powi(2)).sum::<f64>() / (mids.len() - 1) as f64 / mids.len() as f64).sqrt()
    } else {
        data.noise_rad
    };
    let offset = last - centre;
    let sigma = se.max(data.noise_rad / ((n - i) as f64).sqrt());
    let off_centre = offset.abs() > 3.0 * sigma && offset.abs() > 0.1f64.to_radians();
    let kg = setup.gravity_stiffness();
    let min_friction_nm = kg * trig::sin(offset).abs();
    let summary = if off_centre {
        format!(
            "comes to rest at t = {:.2} s {:+.2}° off the centre of its last swings (± {:.2}°) and stays there {:.1} s: dry friction holds it (τ_f ≥ {:.2e} N·m) — evidence for friction, not an offset of the sensor",
            data.t_s[i],
            offset.to_degrees(),
            sigma.to_degrees(),
            duration,
            min_friction_nm
        )
    } else {
        format!("comes to rest at t = {:.2} s at the centre of its last swings ({:+.2}° ± {:.2}°)", data.t_s[i], offset.to_degrees(), sigma.to_degrees())
    };
    Some(RestAtEnd {
        from_t_s: data.t_s[i],
        duration_s: duration,
        offset_deg: offset.to_degrees(),
        offset_sigma_deg: sigma.to_degrees(),
        min_friction_nm,
        off_centre,
        summary,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Effect;

    fn budget(model: Hypothesis) -> LossBudget {
        LossBudget { model, amplitude_deg: 10.0, terms: Vec::new(), dominant: LossLaw::QuadraticDrag, agrees: true, summary: String::new() }
    }

    #[test]
    fn the_budgets_fit_is_named_in_json_and_in_words() {
        let json = |h| serde_json::to_value(budget(h)).unwrap()["model"].clone();
        assert_eq!(json(Hypothesis::None), "baseline");
        assert_eq!(json(Hypothesis::One(Effect::CoulombFriction)), "coulomb_friction");
        assert_eq!(json(Hypothesis::pair(Effect::HingeStiffness, Effect::ViscousDamping)), "viscous_damping+hinge_stiffness");
        assert_eq!(budget(Hypothesis::None).fit_words(), "baseline");
        assert_eq!(budget(Hypothesis::pair(Effect::HingeStiffness, Effect::ViscousDamping)).fit_words(), "viscous damping β + hinge stiffness k_h");
    }
}
