//! The hypotheses a diagnosis weighs and the rules that turn their scores into a verdict, in
//! one place and without a fit in sight (every rule here is unit-tested on made-up scores).
//!
//! A [`Hypothesis`] is `none` (the paper's model, with the record's sensor terms), one effect,
//! or a pair. Each fitted hypothesis is scored by its ΔBIC against `none` on the record's
//! effective sample count; [`posteriors`] turns the scores into probabilities under a prior that
//! gives each model size (none, one effect, a pair) the same total weight; [`classes`] merges
//! hypotheses the record cannot tell apart (twins); [`decide`] picks the verdict's class; the
//! words of a probability come from [`Confidence::of`].

use std::fmt;

use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::model::{Effect, UnknownEffect};
use crate::order::order_by;

/// One hypothesis about what is at work besides the paper's model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Hypothesis {
    /// The paper's model alone (with the record's sensor terms).
    #[default]
    None,
    /// One effect.
    One(Effect),
    /// Two effects at once, in the order of [`Effect::ALL`] (see [`Hypothesis::pair`]).
    Pair(Effect, Effect),
}

impl Hypothesis {
    /// The pair of `a` and `b` in a canonical order (so that a+b and b+a are one hypothesis).
    pub fn pair(a: Effect, b: Effect) -> Hypothesis {
        if a <= b { Hypothesis::Pair(a, b) } else { Hypothesis::Pair(b, a) }
    }

    /// Its effects (none, one or two).
    pub fn effects(self) -> impl Iterator<Item = Effect> {
        let (a, b, n) = match self {
            Hypothesis::None => (Effect::ViscousDamping, Effect::ViscousDamping, 0),
            Hypothesis::One(e) => (e, e, 1),
            Hypothesis::Pair(a, b) => (a, b, 2),
        };
        [a, b].into_iter().take(n)
    }

    /// Does it hold `e`?
    pub fn contains(self, e: Effect) -> bool {
        self.effects().any(|x| x == e)
    }

    /// It without `e` (itself when it does not hold `e`): a pair's other effect, or none.
    pub fn without(self, e: Effect) -> Hypothesis {
        match self {
            Hypothesis::One(a) if a == e => Hypothesis::None,
            Hypothesis::Pair(a, b) if a == e => Hypothesis::One(b),
            Hypothesis::Pair(a, b) if b == e => Hypothesis::One(a),
            h => h,
        }
    }

    /// How many effects it adds (its model size: 0, 1 or 2).
    pub fn size(self) -> usize {
        self.effects().count()
    }
}

/// `none`, `viscous_damping`, `coulomb_friction+angle_offset`: the JSON's strings.
impl fmt::Display for Hypothesis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Hypothesis::None => f.write_str("none"),
            Hypothesis::One(e) => write!(f, "{e}"),
            Hypothesis::Pair(a, b) => write!(f, "{a}+{b}"),
        }
    }
}

impl Serialize for Hypothesis {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// Read from its name (`none`, an effect's, two joined by `+`): at the edges only (JSON, the
/// page's guess list).
impl FromStr for Hypothesis {
    type Err = UnknownEffect;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "none" {
            return Ok(Hypothesis::None);
        }
        match s.split_once('+') {
            Some((a, b)) => Ok(Hypothesis::pair(a.parse()?, b.parse()?)),
            None => Ok(Hypothesis::One(s.parse()?)),
        }
    }
}

impl<'de> Deserialize<'de> for Hypothesis {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// A fitted hypothesis as the rules see it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Score {
    pub hypothesis: Hypothesis,
    /// BIC − the `none` hypothesis' BIC (negative: better).
    pub delta_bic: f64,
    /// False for a physically impossible fit ([`super::impossible`]): it gets no weight.
    pub possible: bool,
}

/// The prior probability of `h` when the space holds `singles` single effects and `pairs`
/// pairs: each model size that is present (none; one effect; a pair) gets the same total
/// weight, shared equally within it. Equal weight per size, not per hypothesis, so that adding
/// pairs to the space does not by itself make "something is at work" more probable (Scott &
/// Berger 2010, the multiplicity correction of variable selection).
pub fn prior(h: Hypothesis, singles: usize, pairs: usize) -> f64 {
    let sizes = 1 + usize::from(singles > 0) + usize::from(pairs > 0);
    let within = match h {
        Hypothesis::None => 1,
        Hypothesis::One(_) => singles,
        Hypothesis::Pair(..) => pairs,
    };
    if within == 0 { 0.0 } else { 1.0 / (sizes * within) as f64 }
}

/// Posterior probability of each score: P(h) ∝ prior(h) · exp(−ΔBIC_h/2) (Schwarz's
/// approximation of the marginal likelihood), 0 for an impossible fit or a non-finite score.
/// `singles` and `pairs` count the whole hypothesis space (for the prior), fitted or not.
pub fn posteriors(scores: &[Score], singles: usize, pairs: usize) -> Vec<f64> {
    // Log-weights, then relative to the largest (so that no weight overflows), normalised.
    let mut w = vec![f64::NEG_INFINITY; scores.len()];
    for (w, s) in w.iter_mut().zip(scores) {
        if s.possible && s.delta_bic.is_finite() {
            *w = prior(s.hypothesis, singles, pairs).ln() - s.delta_bic / 2.0;
        }
    }
    let top = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        return vec![0.0; scores.len()];
    }
    let mut total = 0.0;
    for x in &mut w {
        *x = (*x - top).exp();
        total += *x;
    }
    for x in &mut w {
        *x /= total;
    }
    w
}

/// Hypotheses this record cannot tell apart, as one: indices into the scores, the simplest
/// first (fewest effects; among those the most probable: the one the verdict names), and their
/// summed posterior.
#[derive(Clone, Debug, PartialEq)]
pub struct Class {
    pub members: Vec<usize>,
    pub probability: f64,
}

/// Below this posterior a hypothesis is not compared with others: it forms a class of its own
/// (it cannot move any class' probability by a visible amount).
const NEGLIGIBLE: f64 = 1e-9;

/// Group the hypotheses into classes: in order of posterior, each joins the first class whose
/// most probable member is its twin (`twins(i, j)`: the record cannot tell them apart), else
/// it starts a class of its own. Classes come most probable first; within one, the simplest
/// member leads (a pair that the record cannot tell from one of its effects alone is that
/// effect: the second adds nothing this record shows).
pub fn classes(scores: &[Score], post: &[f64], twins: impl Fn(usize, usize) -> bool) -> Vec<Class> {
    let mut key = Vec::with_capacity(post.len());
    for p in post {
        key.push(-p);
    }
    let order = order_by(&key);
    let mut out: Vec<Class> = vec![];
    for i in order {
        let joined = if post[i] > NEGLIGIBLE { out.iter_mut().find(|c| post[c.members[0]] > NEGLIGIBLE && twins(c.members[0], i)) } else { None };
        match joined {
            Some(c) => {
                c.members.push(i);
                c.probability += post[i];
            }
            None => out.push(Class { members: vec![i], probability: post[i] }),
        }
    }
    for c in &mut out {
        // A sum of posteriors that add up to one may round above it.
        c.probability = c.probability.min(1.0);
        // Size first (a posterior is at most 1), then the most probable.
        key.clear();
        for &i in &c.members {
            key.push(2.0 * scores[i].hypothesis.size() as f64 - post[i]);
        }
        let members = std::mem::take(&mut c.members);
        for k in order_by(&key) {
            c.members.push(members[k]);
        }
    }
    key.clear();
    for c in &out {
        key.push(-c.probability);
    }
    let mut sorted = Vec::with_capacity(out.len());
    for k in order_by(&key) {
        sorted.push(Class { members: std::mem::take(&mut out[k].members), probability: out[k].probability });
    }
    sorted
}

/// `none` is the verdict only while its class holds at least this probability: below it,
/// something beyond the paper's model is more probable than not.
pub const NONE_THRESHOLD: f64 = 0.5;

/// The verdict's class and the probabilities it is stated with.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    /// Index into the classes.
    pub class: usize,
    /// The posterior of the class holding `none` (0 when none was not scored).
    pub none_probability: f64,
    /// The posterior of the verdict's class.
    pub probability: f64,
}

/// The verdict: the class holding `none` while its probability is at least
/// [`NONE_THRESHOLD`], otherwise the most probable class without `none`. `None` when there are
/// no classes.
pub fn decide(scores: &[Score], classes: &[Class]) -> Option<Decision> {
    let holds_none = |c: &Class| c.members.iter().any(|&i| scores[i].hypothesis == Hypothesis::None);
    let none_class = classes.iter().position(holds_none);
    let none_probability = none_class.map_or(0.0, |i| classes[i].probability);
    let class = match none_class {
        Some(i) if none_probability >= NONE_THRESHOLD => i,
        _ => classes.iter().position(|c| !holds_none(c)).or(none_class)?,
    };
    Some(Decision { class, none_probability, probability: classes[class].probability })
}

/// How sure a verdict is, in words, from its probability alone (the one rule for it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Confidence {
    /// Probability ≥ 0.9.
    High,
    /// 0.6 ≤ probability < 0.9.
    Moderate,
    /// Below 0.6.
    #[default]
    Low,
}

impl Confidence {
    /// The words for probability `p`.
    pub fn of(p: f64) -> Confidence {
        if p >= 0.9 {
            Confidence::High
        } else if p >= 0.6 {
            Confidence::Moderate
        } else {
            Confidence::Low
        }
    }

    /// `high`, `moderate` or `low`.
    pub fn name(self) -> &'static str {
        match self {
            Confidence::High => "high",
            Confidence::Moderate => "moderate",
            Confidence::Low => "low",
        }
    }
}

impl fmt::Display for Confidence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Can the record tell two fitted predictions apart? With σ² the misfit scale (the best fit's
/// RSS/n) and n_eff the effective sample count, the record separates them by about
/// n_eff · mean((a − b)²)/σ² in BIC (what the better would gain over the worse were it true):
/// below [`super::TIE_DELTA_BIC`] they are twins.
pub fn twins(a: &[f64], b: &[f64], sigma2: f64, n_eff: f64) -> bool {
    if a.len() != b.len() || a.is_empty() {
        return false;
    }
    let ms = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64;
    n_eff * ms / sigma2.max(1e-300) < super::TIE_DELTA_BIC
}

#[cfg(test)]
mod tests {
    use super::*;
    use Effect::*;

    fn s(h: Hypothesis, d: f64) -> Score {
        Score { hypothesis: h, delta_bic: d, possible: true }
    }

    #[test]
    fn names_are_the_json_strings() {
        assert_eq!(Hypothesis::None.to_string(), "none");
        assert_eq!(Hypothesis::One(ViscousDamping).to_string(), "viscous_damping");
        assert_eq!(Hypothesis::pair(TimeScale, CoulombFriction).to_string(), "coulomb_friction+time_scale");
        assert_eq!(Hypothesis::pair(TimeScale, CoulombFriction), Hypothesis::pair(CoulombFriction, TimeScale));
        assert_eq!(serde_json::to_string(&Hypothesis::One(AngleOffset)).unwrap(), "\"angle_offset\"");
        assert!(Hypothesis::pair(HingeStiffness, AddedInertia).contains(HingeStiffness));
        for h in [Hypothesis::None, Hypothesis::One(GyroBias), Hypothesis::pair(ZeroDrift, ViscousDamping)] {
            assert_eq!(h.to_string().parse::<Hypothesis>(), Ok(h));
        }
        assert!("viscous_damping+wind".parse::<Hypothesis>().is_err());
        assert_eq!(Hypothesis::None.size(), 0);
    }

    #[test]
    fn without_an_effect_is_the_smaller_hypothesis() {
        let p = Hypothesis::pair(CoulombFriction, ViscousDamping);
        assert_eq!(p.without(CoulombFriction), Hypothesis::One(ViscousDamping));
        assert_eq!(p.without(ViscousDamping), Hypothesis::One(CoulombFriction));
        assert_eq!(p.without(ViscousDamping).without(CoulombFriction), Hypothesis::None);
        assert_eq!(p.without(HingeStiffness), p);
        assert_eq!(Hypothesis::One(HingeStiffness).without(HingeStiffness), Hypothesis::None);
        assert_eq!(Hypothesis::None.without(HingeStiffness), Hypothesis::None);
    }

    #[test]
    fn each_model_size_gets_a_third_of_the_prior() {
        let total_one: f64 = (0..7).map(|_| prior(Hypothesis::One(ViscousDamping), 7, 21)).sum();
        let total_pair: f64 = (0..21).map(|_| prior(Hypothesis::pair(ViscousDamping, HingeStiffness), 7, 21)).sum();
        assert!((prior(Hypothesis::None, 7, 21) - 1.0 / 3.0).abs() < 1e-12);
        assert!((total_one - 1.0 / 3.0).abs() < 1e-12 && (total_pair - 1.0 / 3.0).abs() < 1e-12);
        // No pairs in the space: none and the singles share it.
        assert!((prior(Hypothesis::None, 1, 0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn posteriors_follow_bic_and_the_prior_and_sum_to_one() {
        let sc = [s(Hypothesis::None, 0.0), s(Hypothesis::One(ViscousDamping), -20.0), s(Hypothesis::One(CoulombFriction), -18.0)];
        let p = posteriors(&sc, 2, 0);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // prior 1/2 for none, 1/4 for each single: odds viscous : friction = e^1.
        assert!((p[1] / p[2] - 1f64.exp()).abs() < 1e-9);
        assert!((p[1] / p[0] - 0.5 * 10f64.exp()).abs() < 1e-6);
        let mut bad = sc;
        bad[1].possible = false;
        assert_eq!(posteriors(&bad, 2, 0)[1], 0.0);
    }

    #[test]
    fn twins_merge_into_one_class_and_share_its_probability() {
        // added inertia and a clock error are exactly the same prediction with C fitted.
        let sc = [
            s(Hypothesis::None, 0.0),
            s(Hypothesis::One(AddedInertia), -40.0),
            s(Hypothesis::One(TimeScale), -40.0),
            s(Hypothesis::One(HingeStiffness), -35.0),
        ];
        let p = posteriors(&sc, 3, 0);
        let cl = classes(&sc, &p, |a, b| (a == 1 && b == 2) || (a == 2 && b == 1));
        assert_eq!(cl[0].members.len(), 2);
        assert!((cl[0].probability - (p[1] + p[2])).abs() < 1e-12);
        let d = decide(&sc, &cl).unwrap();
        assert_eq!(d.class, 0);
        assert!(d.probability > 0.9, "{d:?}");
        // Without the twin rule each would be stated at under one half.
        assert!(p[1] < 0.5 && p[2] < 0.5);
    }

    #[test]
    fn a_pair_twinned_with_one_of_its_effects_is_that_effect() {
        let sc = [s(Hypothesis::None, 0.0), s(Hypothesis::pair(ViscousDamping, HingeStiffness), -30.0), s(Hypothesis::One(ViscousDamping), -29.0)];
        let p = posteriors(&sc, 2, 1);
        assert!(p[1] > p[2]);
        let cl = classes(&sc, &p, |a, b| a.min(b) == 1 && a.max(b) == 2);
        assert_eq!(cl[0].members, vec![2, 1]);
    }

    #[test]
    fn none_is_never_the_verdict_below_one_half() {
        // none 0.4 against two effects at 0.3 each: none is the most probable single
        // hypothesis, but something is at work with probability 0.6.
        let sc = [s(Hypothesis::None, 0.0), s(Hypothesis::One(ViscousDamping), 0.0), s(Hypothesis::One(CoulombFriction), 0.0)];
        let p = [0.4, 0.3, 0.3];
        let cl = classes(&sc, &p, |_, _| false);
        let d = decide(&sc, &cl).unwrap();
        assert_ne!(sc[cl[d.class].members[0]].hypothesis, Hypothesis::None);
        assert!((d.none_probability - 0.4).abs() < 1e-12 && (d.probability - 0.3).abs() < 1e-12);
        assert_eq!(Confidence::of(d.probability), Confidence::Low);
        // At 0.5 or more, none.
        let p = [0.55, 0.25, 0.2];
        let cl = classes(&sc, &p, |_, _| false);
        let d = decide(&sc, &cl).unwrap();
        assert_eq!(sc[cl[d.class].members[0]].hypothesis, Hypothesis::None);
        assert_eq!(Confidence::of(d.probability), Confidence::Low);
    }

    #[test]
    fn confidence_words_come_from_the_probability_alone() {
        assert_eq!(Confidence::of(0.999), Confidence::High);
        assert_eq!(Confidence::of(0.9), Confidence::High);
        assert_eq!(Confidence::of(0.89), Confidence::Moderate);
        assert_eq!(Confidence::of(0.6), Confidence::Moderate);
        assert_eq!(Confidence::of(0.105), Confidence::Low);
        assert_eq!(Confidence::of(f64::NAN), Confidence::Low);
    }

    #[test]
    fn twin_test_scales_with_the_record() {
        let a: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.01).sin()).collect();
        let b: Vec<f64> = a.iter().map(|x| x + 0.001).collect();
        // A difference of 0.001 against σ = 0.01: indistinguishable over 100 effective samples,
        // told apart over 100 000.
        assert!(twins(&a, &b, 1e-4, 100.0));
        assert!(!twins(&a, &b, 1e-4, 100_000.0));
    }
}
