//! Flow profiles V0(t): the free-stream speed along +x, in m/s.
//!
//! The seed names a constant flow, the harmonic flow of its Fig. 8 (V0 = 10(1 + sin 1.12t)), a flow
//! "decreasing in time in a harmonic behaviour", pulses and poly-harmonic forms; a table makes any
//! measured or designed profile usable. Each profile gives V0(t), its time derivative (needed on
//! the sliding surface of the paper's tip-sign form) and the instants where it is not smooth, so
//! that the integrator steps to them exactly.

use serde::{Deserialize, Serialize};

use super::spec::{ParamError, Spec, check_range};

use crate::trig;

/// Largest flow speed accepted anywhere, m/s.
pub const MAX_SPEED_M_S: f64 = 500.0;

/// Shape of a pulse's edges.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PulseShape {
    /// Instant jumps (discontinuous V0; the integrator stops at each edge).
    Rectangular,
    /// Raised-cosine edges lasting `rise_s` each (V0 continuously differentiable).
    Smooth {
        /// Duration of each edge, s.
        rise_s: f64,
    },
}

/// Pulse phases of a [`Piece`].
const PHASE_BEFORE: u8 = 0;
const PHASE_RISE: u8 = 1;
const PHASE_HOLD: u8 = 2;
const PHASE_FALL: u8 = 3;
const PHASE_OFF: u8 = 4;

/// One smooth piece of a piecewise flow profile: pulse number and phase, or table interval.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Piece {
    /// Pulse number, or index of the table knot that ends the interval.
    pub index: u32,
    /// Pulse phase (before, rise, hold, fall, off); 0 for tables.
    pub phase: u8,
}

/// A flow profile V0(t) in m/s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[derive(Default)]
pub enum Flow {
    /// No flow: still air (seed eq. 2).
    #[default]
    Still,
    /// V0 = v.
    Constant {
        /// Speed, m/s.
        v_m_s: f64,
    },
    /// V0 = V̄·(1 + a·sin(ωt + ϕ)); the seed's Fig. 8 is V̄ = 10, a = 1, ω = 1.12, ϕ = 0.
    Harmonic {
        /// Mean speed V̄, m/s.
        mean_m_s: f64,
        /// Relative amplitude a (dimensionless).
        amp: f64,
        /// Angular frequency ω, rad/s.
        omega_rad_s: f64,
        /// Phase ϕ, rad.
        phase_rad: f64,
    },
    /// A harmonic flow decreasing in time: V0 = V̄·e^(−t/τ)·(1 + a·sin(ωt + ϕ)).
    DecayingHarmonic {
        /// Initial mean speed V̄, m/s.
        mean_m_s: f64,
        /// Relative amplitude a.
        amp: f64,
        /// Angular frequency ω, rad/s.
        omega_rad_s: f64,
        /// Phase ϕ, rad.
        phase_rad: f64,
        /// Decay time τ, s.
        decay_s: f64,
    },
    /// Pulses: V0 = base, rising to peak for `width_s` from `start_s`; repeated every `period_s`
    /// (`count` times, or for ever when `count` is 0) when `period_s` > 0.
    Pulse {
        /// Speed between pulses, m/s.
        base_m_s: f64,
        /// Speed during a pulse, m/s.
        peak_m_s: f64,
        /// Start of the first pulse, s.
        start_s: f64,
        /// Duration of each pulse, s.
        width_s: f64,
        /// Repetition period, s (0: a single pulse).
        period_s: f64,
        /// Number of pulses in a train (0: unlimited).
        count: u32,
        /// Edge shape.
        shape: PulseShape,
    },
    /// A poly-harmonic sum: V0 = V̄ + Σ_k A_k sin(ω_k t + ϕ_k).
    PolyHarmonic {
        /// Mean speed V̄, m/s.
        mean_m_s: f64,
        /// Amplitudes A_k, m/s.
        amps_m_s: Vec<f64>,
        /// Angular frequencies ω_k, rad/s.
        omegas_rad_s: Vec<f64>,
        /// Phases ϕ_k, rad.
        phases_rad: Vec<f64>,
    },
    /// A table (t, V0), linearly interpolated, held constant outside its range.
    Table {
        /// Times, s, strictly increasing.
        t_s: Vec<f64>,
        /// Speeds, m/s.
        v_m_s: Vec<f64>,
    },
}

impl Flow {
    /// The seed's Fig. 8 flow: V0 = 10(1 + sin 1.12 t) m/s.
    pub fn paper_fig8() -> Flow {
        Flow::Harmonic { mean_m_s: 10.0, amp: 1.0, omega_rad_s: 1.12, phase_rad: 0.0 }
    }

    /// True for still air (V0 ≡ 0), which lets the model use eq. (2) directly.
    pub fn is_still(&self) -> bool {
        match self {
            Flow::Still => true,
            Flow::Constant { v_m_s } => *v_m_s == 0.0,
            _ => false,
        }
    }

    /// Pulse envelope in [0, 1] at time t, and its derivative.
    fn pulse_shape(t: f64, start: f64, width: f64, period: f64, count: u32, shape: PulseShape) -> (f64, f64) {
        if t < start {
            return (0.0, 0.0);
        }
        let (k, tau) = if period > 0.0 {
            let k = ((t - start) / period).floor();
            (k, t - start - k * period)
        } else {
            (0.0, t - start)
        };
        if count > 0 && k >= count as f64 {
            return (0.0, 0.0);
        }
        if tau >= width {
            return (0.0, 0.0);
        }
        match shape {
            PulseShape::Rectangular => (1.0, 0.0),
            PulseShape::Smooth { rise_s } => {
                let r = rise_s.min(0.5 * width);
                let pi = std::f64::consts::PI;
                if r <= 0.0 {
                    (1.0, 0.0)
                } else if tau < r {
                    (0.5 * (1.0 - trig::cos(pi * tau / r)), 0.5 * pi / r * trig::sin(pi * tau / r))
                } else if tau > width - r {
                    let u = width - tau;
                    (0.5 * (1.0 - trig::cos(pi * u / r)), -0.5 * pi / r * trig::sin(pi * u / r))
                } else {
                    (1.0, 0.0)
                }
            }
        }
    }

    /// The smooth piece of a piecewise profile (pulse phase, table interval) that holds just after
    /// `t`. The integrator fixes it at the start of each piece (it is part of the mode), so the
    /// right-hand side stays smooth up to and including the breakpoint that ends the piece.
    pub fn piece_at(&self, t: f64) -> Piece {
        let probe = match self.next_breakpoint(t) {
            Some(b) => 0.5 * (t + b),
            None => t + 1.0,
        };
        match self {
            Flow::Pulse { start_s, width_s, period_s, count, shape, .. } => {
                if probe < *start_s {
                    return Piece { index: 0, phase: PHASE_BEFORE };
                }
                let k = if *period_s > 0.0 { ((probe - start_s) / period_s).floor() } else { 0.0 };
                let tau = probe - start_s - k * period_s;
                let r = match shape {
                    PulseShape::Rectangular => 0.0,
                    PulseShape::Smooth { rise_s } => rise_s.min(0.5 * width_s),
                };
                let phase = if (*count > 0 && k >= *count as f64) || (*period_s <= 0.0 && k > 0.0) || tau >= *width_s {
                    PHASE_OFF
                } else if tau < r {
                    PHASE_RISE
                } else if tau > width_s - r {
                    PHASE_FALL
                } else {
                    PHASE_HOLD
                };
                Piece { index: k as u32, phase }
            }
            Flow::Table { t_s, .. } => Piece { index: t_s.partition_point(|&x| x <= probe) as u32, phase: 0 },
            _ => Piece::default(),
        }
    }

    /// V0 and dV0/dt on a given smooth piece, extended smoothly beyond it (m/s, m/s²).
    #[inline]
    pub fn eval_piece(&self, t: f64, piece: Piece) -> (f64, f64) {
        match self {
            Flow::Pulse { base_m_s, peak_m_s, start_s, width_s, period_s, shape, .. } => {
                let dv = peak_m_s - base_m_s;
                let tau = t - start_s - piece.index as f64 * period_s;
                let r = match shape {
                    PulseShape::Rectangular => 0.0,
                    PulseShape::Smooth { rise_s } => rise_s.min(0.5 * width_s),
                };
                let pi = std::f64::consts::PI;
                let (s, ds) = match piece.phase {
                    PHASE_HOLD => (1.0, 0.0),
                    PHASE_RISE => (0.5 * (1.0 - trig::cos(pi * tau / r)), 0.5 * pi / r * trig::sin(pi * tau / r)),
                    PHASE_FALL => {
                        let u = width_s - tau;
                        (0.5 * (1.0 - trig::cos(pi * u / r)), -0.5 * pi / r * trig::sin(pi * u / r))
                    }
                    _ => (0.0, 0.0),
                };
                (base_m_s + dv * s, dv * ds)
            }
            Flow::Table { t_s, v_m_s } => {
                let n = t_s.len().min(v_m_s.len());
                let i = piece.index as usize;
                if n == 0 {
                    (0.0, 0.0)
                } else if i == 0 {
                    (v_m_s[0], 0.0)
                } else if i >= n {
                    (v_m_s[n - 1], 0.0)
                } else {
                    let slope = (v_m_s[i] - v_m_s[i - 1]) / (t_s[i] - t_s[i - 1]);
                    (v_m_s[i - 1] + slope * (t - t_s[i - 1]), slope)
                }
            }
            _ => self.eval(t),
        }
    }

    /// V0(t) in m/s and dV0/dt in m/s².
    #[inline]
    pub fn eval(&self, t: f64) -> (f64, f64) {
        match self {
            Flow::Still => (0.0, 0.0),
            Flow::Constant { v_m_s } => (*v_m_s, 0.0),
            Flow::Harmonic { mean_m_s, amp, omega_rad_s, phase_rad } => {
                let (s, c) = trig::sin_cos(omega_rad_s * t + phase_rad);
                (mean_m_s * (1.0 + amp * s), mean_m_s * amp * omega_rad_s * c)
            }
            Flow::DecayingHarmonic { mean_m_s, amp, omega_rad_s, phase_rad, decay_s } => {
                let (s, c) = trig::sin_cos(omega_rad_s * t + phase_rad);
                let e = (-t / decay_s).exp();
                let v = mean_m_s * e * (1.0 + amp * s);
                (v, -v / decay_s + mean_m_s * e * amp * omega_rad_s * c)
            }
            Flow::Pulse { base_m_s, peak_m_s, start_s, width_s, period_s, count, shape } => {
                let (s, ds) = Self::pulse_shape(t, *start_s, *width_s, *period_s, *count, *shape);
                (base_m_s + (peak_m_s - base_m_s) * s, (peak_m_s - base_m_s) * ds)
            }
            Flow::PolyHarmonic { mean_m_s, amps_m_s, omegas_rad_s, phases_rad } => {
                let mut v = *mean_m_s;
                let mut dv = 0.0;
                for ((a, w), p) in amps_m_s.iter().zip(omegas_rad_s).zip(phases_rad) {
                    let (s, c) = trig::sin_cos(w * t + p);
                    v += a * s;
                    dv += a * w * c;
                }
                (v, dv)
            }
            Flow::Table { t_s, v_m_s } => table_eval(t_s, v_m_s, t),
        }
    }

    /// V0(t) in m/s.
    pub fn v0(&self, t: f64) -> f64 {
        self.eval(t).0
    }

    /// The first instant strictly after `t` at which V0 or its derivative jumps, s.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        match self {
            Flow::Pulse { start_s, width_s, period_s, count, shape, .. } => {
                let r = match shape {
                    PulseShape::Rectangular => 0.0,
                    PulseShape::Smooth { rise_s } => rise_s.min(0.5 * width_s),
                };
                // Edges within one pulse, relative to its start.
                let mut edges = vec![0.0, *width_s];
                if r > 0.0 {
                    edges = vec![0.0, r, width_s - r, *width_s];
                }
                let first_k = if *period_s > 0.0 && t > *start_s { ((t - start_s) / period_s).floor().max(0.0) } else { 0.0 };
                for dk in 0..3 {
                    let k = first_k + dk as f64;
                    if *count > 0 && k >= *count as f64 {
                        return None;
                    }
                    if *period_s <= 0.0 && k > 0.0 {
                        return None;
                    }
                    let p0 = start_s + k * period_s;
                    for e in &edges {
                        let b = p0 + e;
                        if b > t * (1.0 + 1e-15) + 1e-15 {
                            return Some(b);
                        }
                    }
                }
                None
            }
            Flow::Table { t_s, .. } => t_s.iter().copied().find(|&k| k > t * (1.0 + 1e-15) + 1e-15),
            _ => None,
        }
    }

    /// Check every number; the message names the flow parameter and its range.
    pub fn validate(&self) -> Result<(), ParamError> {
        let sp = |k: &str, v: f64| check_range(&format!("flow: {k}"), v, -MAX_SPEED_M_S, true, MAX_SPEED_M_S, true, "m/s");
        let w = |k: &str, v: f64| check_range(&format!("flow: {k}"), v, 0.0, true, 1e4, true, "rad/s");
        let ph = |k: &str, v: f64| check_range(&format!("flow: {k}"), v, -1e3, true, 1e3, true, "rad");
        match self {
            Flow::Still => {}
            Flow::Constant { v_m_s } => {
                sp("v", *v_m_s)?;
            }
            Flow::Harmonic { mean_m_s, amp, omega_rad_s, phase_rad } => {
                sp("mean", *mean_m_s)?;
                check_range("flow: amp", *amp, -100.0, true, 100.0, true, "")?;
                sp("mean·(1+|amp|)", mean_m_s * (1.0 + amp.abs()))?;
                w("omega", *omega_rad_s)?;
                ph("phase", *phase_rad)?;
            }
            Flow::DecayingHarmonic { mean_m_s, amp, omega_rad_s, phase_rad, decay_s } => {
                sp("mean", *mean_m_s)?;
                check_range("flow: amp", *amp, -100.0, true, 100.0, true, "")?;
                sp("mean·(1+|amp|)", mean_m_s * (1.0 + amp.abs()))?;
                w("omega", *omega_rad_s)?;
                ph("phase", *phase_rad)?;
                check_range("flow: tau", *decay_s, 0.0, false, 1e9, true, "s")?;
            }
            Flow::Pulse { base_m_s, peak_m_s, start_s, width_s, period_s, shape, .. } => {
                sp("base", *base_m_s)?;
                sp("peak", *peak_m_s)?;
                check_range("flow: start", *start_s, -1e9, true, 1e9, true, "s")?;
                check_range("flow: width", *width_s, 0.0, false, 1e9, true, "s")?;
                check_range("flow: period", *period_s, 0.0, true, 1e9, true, "s")?;
                if *period_s > 0.0 && period_s < width_s {
                    return Err(ParamError::new("flow: period", period_s, format!("0 (single pulse) or at least the width {width_s} s")));
                }
                if let PulseShape::Smooth { rise_s } = shape {
                    check_range("flow: rise", *rise_s, 0.0, true, 0.5 * width_s, true, "s (at most half the width)")?;
                }
            }
            Flow::PolyHarmonic { mean_m_s, amps_m_s, omegas_rad_s, phases_rad } => {
                sp("mean", *mean_m_s)?;
                if amps_m_s.len() != omegas_rad_s.len() || amps_m_s.len() != phases_rad.len() || amps_m_s.is_empty() || amps_m_s.len() > 64 {
                    return Err(ParamError::new(
                        "flow poly: amps/omegas/phases",
                        format!("{}/{}/{} terms", amps_m_s.len(), omegas_rad_s.len(), phases_rad.len()),
                        "lists of equal length, 1 to 64 terms",
                    ));
                }
                let mut total = mean_m_s.abs();
                for k in 0..amps_m_s.len() {
                    sp("amps", amps_m_s[k])?;
                    w("omegas", omegas_rad_s[k])?;
                    ph("phases", phases_rad[k])?;
                    total += amps_m_s[k].abs();
                }
                sp("mean + Σ|amps|", total)?;
            }
            Flow::Table { t_s, v_m_s } => {
                if t_s.len() != v_m_s.len() || t_s.is_empty() {
                    return Err(ParamError::new(
                        "flow table",
                        format!("{} times and {} speeds", t_s.len(), v_m_s.len()),
                        "equal, non-zero numbers of times and speeds",
                    ));
                }
                for i in 0..t_s.len() {
                    check_range(&format!("flow table: t at row {}", i + 1), t_s[i], -1e9, true, 1e9, true, "s")?;
                    sp(&format!("table v at row {}", i + 1), v_m_s[i])?;
                    if i > 0 && t_s[i] <= t_s[i - 1] {
                        return Err(ParamError::new(
                            format!("flow table: t at row {}", i + 1),
                            t_s[i],
                            format!("times strictly increasing (previous {})", t_s[i - 1]),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Parse the command-line / URL form, e.g. `harmonic:mean=10,amp=1,omega=1.12,phase=0`.
    ///
    /// Kinds and keys (units: m/s, rad/s, rad, s):
    /// `still`; `constant:v`; `harmonic:mean,amp,omega,phase`; `decaying:mean,amp,omega,phase,tau`;
    /// `pulse:base,peak,start,width,period,count,rise` (rise > 0: smooth edges);
    /// `poly:mean,amps,omegas,phases` (lists separated by `;`); `table:t=0;1;2,v=0;5;5`;
    /// `paper` (the seed's Fig. 8 flow).
    pub fn parse(text: &str) -> Result<Flow, ParamError> {
        let mut s = Spec::parse("--flow", text)?;
        let v = MAX_SPEED_M_S;
        let flow = match s.kind.as_str() {
            "still" | "none" => {
                s.finish(&[])?;
                Flow::Still
            }
            "paper" | "fig8" => {
                s.finish(&[])?;
                Flow::paper_fig8()
            }
            "constant" => {
                let f = Flow::Constant { v_m_s: s.num("v", None, -v, v, "m/s")? };
                s.finish(&["v"])?;
                f
            }
            "harmonic" => {
                let f = Flow::Harmonic {
                    mean_m_s: s.num("mean", None, -v, v, "m/s")?,
                    amp: s.num("amp", Some(1.0), -100.0, 100.0, "")?,
                    omega_rad_s: s.num("omega", None, 0.0, 1e4, "rad/s")?,
                    phase_rad: s.num("phase", Some(0.0), -1e3, 1e3, "rad")?,
                };
                s.finish(&["mean", "amp", "omega", "phase"])?;
                f
            }
            "decaying" | "decaying_harmonic" => {
                let f = Flow::DecayingHarmonic {
                    mean_m_s: s.num("mean", None, -v, v, "m/s")?,
                    amp: s.num("amp", Some(1.0), -100.0, 100.0, "")?,
                    omega_rad_s: s.num("omega", None, 0.0, 1e4, "rad/s")?,
                    phase_rad: s.num("phase", Some(0.0), -1e3, 1e3, "rad")?,
                    decay_s: s.num("tau", None, 1e-9, 1e9, "s")?,
                };
                s.finish(&["mean", "amp", "omega", "phase", "tau"])?;
                f
            }
            "pulse" => {
                let rise = s.num("rise", Some(0.0), 0.0, 1e9, "s")?;
                let count = s.num("count", Some(0.0), 0.0, 1e6, "")?;
                if count.fract() != 0.0 {
                    return Err(ParamError::new("--flow pulse: count", count, "a whole number (0: unlimited)"));
                }
                let f = Flow::Pulse {
                    base_m_s: s.num("base", Some(0.0), -v, v, "m/s")?,
                    peak_m_s: s.num("peak", None, -v, v, "m/s")?,
                    start_s: s.num("start", Some(0.0), -1e9, 1e9, "s")?,
                    width_s: s.num("width", None, 1e-9, 1e9, "s")?,
                    period_s: s.num("period", Some(0.0), 0.0, 1e9, "s")?,
                    count: count as u32,
                    shape: if rise > 0.0 { PulseShape::Smooth { rise_s: rise } } else { PulseShape::Rectangular },
                };
                s.finish(&["base", "peak", "start", "width", "period", "count", "rise"])?;
                f
            }
            "poly" | "polyharmonic" | "poly_harmonic" => {
                let mean = s.num("mean", Some(0.0), -v, v, "m/s")?;
                let amps = s.list("amps")?.unwrap_or_default();
                let omegas = s.list("omegas")?.unwrap_or_default();
                let n = amps.len();
                let phases = s.list("phases")?.unwrap_or_else(|| vec![0.0; n]);
                s.finish(&["mean", "amps", "omegas", "phases"])?;
                Flow::PolyHarmonic { mean_m_s: mean, amps_m_s: amps, omegas_rad_s: omegas, phases_rad: phases }
            }
            "table" => {
                let t = s.list("t")?.unwrap_or_default();
                let vv = s.list("v")?.unwrap_or_default();
                s.finish(&["t", "v"])?;
                Flow::Table { t_s: t, v_m_s: vv }
            }
            other => {
                return Err(ParamError::new(
                    "--flow",
                    format!("unknown flow form '{other}'"),
                    "one of still, constant, harmonic, decaying, pulse, poly, table, paper",
                ));
            }
        };
        flow.validate()?;
        Ok(flow)
    }

    /// A (t, V0) table from CSV text with two numeric columns (header optional), e.g. a wind record.
    pub fn table_from_csv(text: &str) -> Result<Flow, ParamError> {
        let mut t = vec![];
        let mut v = vec![];
        for (i, line) in text.lines().enumerate() {
            let line = line.trim().trim_start_matches('\u{feff}');
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let mut it = line.split([',', ';', '\t', ' ']).filter(|s| !s.is_empty());
            let (Some(a), Some(b)) = (it.next(), it.next()) else {
                return Err(ParamError::new(format!("flow table line {}", i + 1), format!("'{line}'"), "two columns: time in s, speed in m/s"));
            };
            match (a.parse::<f64>(), b.parse::<f64>()) {
                (Ok(x), Ok(y)) => {
                    t.push(x);
                    v.push(y);
                }
                _ if t.is_empty() => continue, // a header row
                _ => return Err(ParamError::new(format!("flow table line {}", i + 1), format!("'{line}'"), "two numbers: time in s, speed in m/s")),
            }
        }
        let f = Flow::Table { t_s: t, v_m_s: v };
        f.validate()?;
        Ok(f)
    }

    /// The command-line form of this flow (inverse of [`Flow::parse`]).
    pub fn to_spec(&self) -> String {
        let j = |v: &[f64]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(";");
        match self {
            Flow::Still => "still".into(),
            Flow::Constant { v_m_s } => format!("constant:v={v_m_s}"),
            Flow::Harmonic { mean_m_s, amp, omega_rad_s, phase_rad } => format!("harmonic:mean={mean_m_s},amp={amp},omega={omega_rad_s},phase={phase_rad}"),
            Flow::DecayingHarmonic { mean_m_s, amp, omega_rad_s, phase_rad, decay_s } => {
                format!("decaying:mean={mean_m_s},amp={amp},omega={omega_rad_s},phase={phase_rad},tau={decay_s}")
            }
            Flow::Pulse { base_m_s, peak_m_s, start_s, width_s, period_s, count, shape } => {
                let rise = match shape {
                    PulseShape::Rectangular => 0.0,
                    PulseShape::Smooth { rise_s } => *rise_s,
                };
                format!("pulse:base={base_m_s},peak={peak_m_s},start={start_s},width={width_s},period={period_s},count={count},rise={rise}")
            }
            Flow::PolyHarmonic { mean_m_s, amps_m_s, omegas_rad_s, phases_rad } => {
                format!("poly:mean={mean_m_s},amps={},omegas={},phases={}", j(amps_m_s), j(omegas_rad_s), j(phases_rad))
            }
            Flow::Table { t_s, v_m_s } => format!("table:t={},v={}", j(t_s), j(v_m_s)),
        }
    }
}

/// Linear interpolation in a table, held constant outside it.
fn table_eval(t_s: &[f64], v: &[f64], t: f64) -> (f64, f64) {
    let n = t_s.len().min(v.len());
    if n == 0 {
        return (0.0, 0.0);
    }
    if t <= t_s[0] {
        return (v[0], 0.0);
    }
    if t >= t_s[n - 1] {
        return (v[n - 1], 0.0);
    }
    // First knot > t.
    let i = t_s[..n].partition_point(|&x| x <= t);
    let (t0, t1, v0, v1) = (t_s[i - 1], t_s[i], v[i - 1], v[i]);
    let slope = (v1 - v0) / (t1 - t0);
    (v0 + slope * (t - t0), slope)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numeric_derivative(f: &Flow, t: f64) -> f64 {
        let h = 1e-6;
        (f.v0(t + h) - f.v0(t - h)) / (2.0 * h)
    }

    #[test]
    fn paper_flow_values() {
        let f = Flow::paper_fig8();
        assert_eq!(f.v0(0.0), 10.0);
        let t_max = std::f64::consts::FRAC_PI_2 / 1.12;
        assert!((f.v0(t_max) - 20.0).abs() < 1e-12);
        assert!(f.v0(3.0 * t_max).abs() < 1e-12);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let flows = [
            Flow::paper_fig8(),
            Flow::DecayingHarmonic { mean_m_s: 8.0, amp: 0.5, omega_rad_s: 2.0, phase_rad: 0.3, decay_s: 5.0 },
            Flow::PolyHarmonic { mean_m_s: 5.0, amps_m_s: vec![1.0, 0.5], omegas_rad_s: vec![1.0, 3.0], phases_rad: vec![0.0, 1.0] },
            Flow::Pulse { base_m_s: 1.0, peak_m_s: 6.0, start_s: 1.0, width_s: 1.0, period_s: 3.0, count: 0, shape: PulseShape::Smooth { rise_s: 0.3 } },
            Flow::Table { t_s: vec![0.0, 1.0, 3.0], v_m_s: vec![0.0, 4.0, 2.0] },
        ];
        for f in &flows {
            for &t in &[0.37, 1.1, 1.5, 2.2, 4.15, 7.2] {
                let (_, dv) = f.eval(t);
                let d = numeric_derivative(f, t);
                assert!((dv - d).abs() < 1e-5 * (1.0 + d.abs()), "{f:?} at {t}: {dv} vs {d}");
            }
        }
    }

    #[test]
    fn pulse_train_and_breakpoints() {
        let f = Flow::Pulse { base_m_s: 0.0, peak_m_s: 5.0, start_s: 1.0, width_s: 0.5, period_s: 2.0, count: 2, shape: PulseShape::Rectangular };
        assert_eq!(f.v0(0.9), 0.0);
        assert_eq!(f.v0(1.2), 5.0);
        assert_eq!(f.v0(1.6), 0.0);
        assert_eq!(f.v0(3.2), 5.0);
        assert_eq!(f.v0(5.2), 0.0, "only two pulses");
        let mut bps = vec![];
        let mut t = 0.0;
        while let Some(b) = f.next_breakpoint(t) {
            bps.push(b);
            t = b;
        }
        assert_eq!(bps, vec![1.0, 1.5, 3.0, 3.5]);
    }

    #[test]
    fn pieces_agree_with_direct_evaluation_inside_and_extend_smoothly() {
        let flows = [
            Flow::Pulse { base_m_s: 1.0, peak_m_s: 6.0, start_s: 1.0, width_s: 1.0, period_s: 3.0, count: 3, shape: PulseShape::Smooth { rise_s: 0.3 } },
            Flow::Pulse { base_m_s: 0.0, peak_m_s: 5.0, start_s: 0.5, width_s: 0.3, period_s: 1.3, count: 5, shape: PulseShape::Rectangular },
            Flow::Table { t_s: vec![0.0, 1.0, 3.0], v_m_s: vec![0.0, 4.0, 2.0] },
        ];
        for f in &flows {
            let mut t = 0.0;
            while t < 12.0 {
                let piece = f.piece_at(t);
                let end = f.next_breakpoint(t).unwrap_or(t + 1.0);
                let mid = 0.5 * (t + end);
                assert_eq!(f.eval_piece(mid, piece), f.eval(mid), "{f:?} at {mid}");
                // At the end of the piece, the piece gives the left limit.
                let left = f.eval(end - 1e-9).0;
                assert!((f.eval_piece(end, piece).0 - left).abs() < 1e-6, "{f:?}: left limit at {end}");
                t = end;
            }
        }
    }

    #[test]
    fn table_interpolates_and_holds() {
        let f = Flow::Table { t_s: vec![0.0, 2.0], v_m_s: vec![0.0, 4.0] };
        assert_eq!(f.v0(1.0), 2.0);
        assert_eq!(f.v0(5.0), 4.0);
        assert_eq!(f.v0(-1.0), 0.0);
        assert_eq!(f.next_breakpoint(0.5), Some(2.0));
        assert_eq!(f.next_breakpoint(2.0), None);
        let g = Flow::table_from_csv("t_s,v_m_s\n0,0\n2,4\n").unwrap();
        assert_eq!(g, f);
        let e = Flow::table_from_csv("t,v\n0,0\n1,x\n").unwrap_err().to_string();
        assert!(e.contains("line 3"), "{e}");
    }

    #[test]
    fn parse_round_trips_and_rejects_bad_input() {
        for text in [
            "still",
            "constant:v=5",
            "harmonic:mean=10,amp=1,omega=1.12,phase=0",
            "decaying:mean=10,amp=0.5,omega=1,phase=0,tau=20",
            "pulse:base=0,peak=8,start=1,width=0.5,period=2,count=3,rise=0.1",
            "poly:mean=5,amps=1;2,omegas=1;3,phases=0;0.5",
            "table:t=0;1;2,v=0;5;5",
        ] {
            let f = Flow::parse(text).unwrap();
            assert_eq!(Flow::parse(&f.to_spec()).unwrap(), f, "{text}");
        }
        assert_eq!(Flow::parse("paper").unwrap(), Flow::paper_fig8());
        let e = Flow::parse("gust:v=3").unwrap_err().to_string();
        assert!(e.contains("unknown flow form 'gust'") && e.contains("harmonic"), "{e}");
        let e = Flow::parse("harmonic:mean=10,omega=-1").unwrap_err().to_string();
        assert!(e.contains("omega") && e.contains("rad/s"), "{e}");
        let e = Flow::parse("constant:v=1e9").unwrap_err().to_string();
        assert!(e.contains("m/s"), "{e}");
        assert!(Flow::parse("table:t=0;0,v=1;2").is_err(), "times must increase");
        assert!(Flow::parse("poly:mean=1,amps=1;2,omegas=1").is_err(), "list lengths must match");
        assert!(Flow::parse("constant:v=1,speed=2").unwrap_err().to_string().contains("unknown key 'speed'"));
    }
}
