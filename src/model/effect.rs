//! What the project knows about each unmodelled effect, in one place: [`Effect`] names it, and
//! its row of the descriptor table ([`Effect::info`], an [`EffectInfo`]) holds its JSON unit
//! suffix, human and CLI units with the conversion, CLI range, whether it acts on the dynamics or
//! only on the recording, the fit's start scale and bounds, the blind generator's magnitudes, the
//! typical range the diagnosis' plausibility check uses, whether it is a lumped-mode candidate,
//! and the page's label and display unit.
//!
//! Why a closed enum with a table of plain data (and a few `fn` pointers) rather than a trait
//! with one object per effect: the set of effects is fixed at compile time and every consumer
//! (CLI, fitter, diagnosis, blind generator, page) needs to iterate over all of them, compare
//! them, sort them, use them as map keys and serialise them by name; an enum is `Copy + Eq + Ord
//! + Hash + Serialize` for free, `match` on it is checked for exhaustiveness (a new effect that a
//! `match` forgets does not compile), and the table keeps each effect's numbers next to each
//! other where they can be read and reviewed together. Trait objects would add allocation or
//! `&'static dyn` plumbing, lose `Ord`/`Hash`/serde, and scatter the numbers over impl blocks.
//!
//! The effect field itself lives in [`super::Effects`] (one `f64` per effect, SI units).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::Params;
use super::effects::theoretical_added_inertia;

/// An unmodelled effect. Serialised (JSON, CLI, the page) as its snake_case name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Effect {
    /// Torque −β·φ̇.
    ViscousDamping,
    /// Pivot friction −τ_f·sign φ̇ with stick–slip.
    CoulombFriction,
    /// Restoring torque −k_h·φ.
    HingeStiffness,
    /// Extra moment of inertia ΔJ.
    AddedInertia,
    /// The sensor's zero: recorded φ = φ + δ.
    AngleOffset,
    /// Clock error: recorded t = s·t.
    TimeScale,
    /// Pivot a distance d below the top edge.
    PivotOffset,
    /// Steady draft added to V0.
    BackgroundDraft,
    /// The sensor's zero drifting: recorded φ = φ + ε·(t − t_start).
    ZeroDrift,
    /// A gyroscope's bias: recorded φ̇ = φ̇ + b.
    GyroBias,
    /// A conical swing seen from the side: the swing's plane turns ([`super::conical`]).
    ConicalSwing,
}

/// What a record measures: the quantity a fit compares with the model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Observable {
    /// The angle φ (video tracking, an encoder, a rotary sensor), rad.
    #[default]
    Angle,
    /// The angular velocity φ̇ (a gyroscope swinging with the pendulum), rad/s.
    AngularVelocity,
}

impl Observable {
    /// In words: `angle`, `angular velocity`.
    pub fn words(self) -> &'static str {
        match self {
            Observable::Angle => "angle",
            Observable::AngularVelocity => "angular velocity",
        }
    }
}

/// Whether an effect changes the motion or only how it is recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// Changes the equation of motion.
    Dynamics,
    /// Applied when a trajectory is sampled (angle or clock of the recording).
    Observation,
}

/// How a CLI value converts to SI.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CliUnit {
    /// The CLI value is the SI value.
    Si,
    /// Degrees on the CLI (deg or deg/s), radians inside (rad or rad/s).
    Degrees,
}

impl CliUnit {
    /// CLI value → SI.
    pub fn to_si(self, v: f64) -> f64 {
        match self {
            CliUnit::Si => v,
            CliUnit::Degrees => v.to_radians(),
        }
    }

    /// SI → CLI value.
    pub fn from_si(self, v: f64) -> f64 {
        match self {
            CliUnit::Si => v,
            CliUnit::Degrees => v.to_degrees(),
        }
    }
}

/// The plate an effect's magnitude is measured against (the virtual plate in lumped mode).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale {
    /// The plate's own moment of inertia J, kg·m².
    pub inertia_kgm2: f64,
    /// Gravity's small-angle stiffness m·g·L/2, N·m/rad.
    pub gravity_stiffness_nm_per_rad: f64,
    /// Plate length L, m.
    pub length_m: f64,
    /// Plate width B, m.
    pub width_m: f64,
    /// Fluid density ρ, kg/m³.
    pub density_kg_m3: f64,
}

impl Scale {
    /// The scales of `p` (J includes the pivot offset of `p`).
    pub fn of(p: &Params) -> Scale {
        Scale {
            inertia_kgm2: p.plate_inertia_kgm2(),
            gravity_stiffness_nm_per_rad: p.mass_kg * p.gravity_m_s2 * p.length_m / 2.0,
            length_m: p.length_m,
            width_m: p.width_m,
            density_kg_m3: p.density_kg_m3,
        }
    }

    /// The flat-plate added inertia ρπB²L³/12, kg·m².
    pub fn theoretical_added_inertia(&self) -> f64 {
        theoretical_added_inertia(self.density_kg_m3, self.width_m, self.length_m)
    }
}

/// The blind generator's magnitude: a uniform draw `u` from `range` (one `gen_range` call), then
/// `value(u, sign, plate, record duration s)` in SI.
#[derive(Clone, Copy)]
pub struct Draw {
    /// Range of the uniform draw.
    pub range: (f64, f64),
    /// The SI value from the draw, a random sign (±1), the plate and the record's duration, s.
    pub value: fn(f64, f64, &Scale, f64) -> f64,
}

/// The typical range of a fitted magnitude, used by the diagnosis' plausibility check.
#[derive(Clone, Copy)]
pub struct Typical {
    /// The quantity compared, from the SI value and the plate (e.g. β/J, 1/s).
    pub measure: fn(f64, &Scale) -> f64,
    /// Its typical range, lo ≤ measure < hi.
    pub range: (f64, f64),
    /// Compared against the plate's geometry (without one, lumped mode, there is nothing to
    /// compare with).
    pub needs_geometry: bool,
    /// What the measure is, with its unit, for a detection limit's words ("° lost per
    /// half-swing": "no pivot friction above 2.1e-4 N·m (0.06 ° lost per half-swing)").
    pub measure_unit: &'static str,
    /// The finding in words, from (SI value, measure, typical range, plate).
    pub words: fn(f64, f64, (f64, f64), &Scale) -> String,
}

impl EffectInfo {
    /// The one kind of record it can show in, as a sensor term or by the motion it makes;
    /// `None`: any record.
    pub fn shows_in(&self) -> Option<Observable> {
        self.sensor.or(self.records)
    }
}

impl Typical {
    /// Is `measure` inside the typical range?
    pub fn contains(&self, measure: f64) -> bool {
        self.range.0 <= measure && measure < self.range.1
    }
}

/// Everything about one effect.
#[derive(Clone, Copy)]
pub struct EffectInfo {
    /// The effect.
    pub effect: Effect,
    /// Its name (CLI, JSON, the page).
    pub name: &'static str,
    /// Its symbol (β, τ_f, …).
    pub symbol: &'static str,
    /// SI unit suffix of JSON parameter names: `{name}_{suffix}`.
    pub si_suffix: &'static str,
    /// SI unit, for people.
    pub si_unit: &'static str,
    /// Unit of the CLI value (`--effect name=value`) and the page's form.
    pub cli_unit: &'static str,
    /// CLI value ↔ SI.
    pub cli: CliUnit,
    /// Accepted CLI values (inclusive).
    pub cli_range: (f64, f64),
    /// The value meaning "absent" (SI; 0, or 1 for a clock ratio).
    pub neutral: f64,
    /// Dynamics or observation.
    pub kind: Kind,
    /// Fit start scale and bounds (scale, lo, hi), SI, from the plate.
    pub fit: fn(&Scale) -> (f64, f64, f64),
    /// The blind generator's magnitude.
    pub draw: Draw,
    /// Its magnitude in the realistic series, where it differs (real rigs lose more to dry
    /// friction than a paper-like plate on a knife edge).
    pub draw_realistic: Option<Draw>,
    /// The typical range (plausibility).
    pub typical: Typical,
    /// A candidate in lumped mode (inertia, clock and pivot position are absorbed into the fitted
    /// natural frequency there, so they cannot be told from it without the geometry).
    pub lumped_candidate: bool,
    /// A candidate in plate mode (a conical swing is a bob's on a string, not a plate's on
    /// its hinge).
    pub plate_candidate: bool,
    /// The one kind of record the motion it makes can show in, where it is not a sensor term
    /// (a conical swing turns the plane a camera sees, not the rate a gyroscope reads); `None`:
    /// any record.
    pub records: Option<Observable>,
    /// The one kind of record it can show in (an angle sensor's zero, a gyroscope's bias);
    /// `None`: any record.
    pub sensor: Option<Observable>,
    /// The page's label of the form field.
    pub label: &'static str,
    /// Unit the page shows fitted values in, and its factor from SI (rad → °, m → mm).
    pub page_unit: (&'static str, f64),
    /// What it adds, in a few words.
    pub description: &'static str,
}

const DEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI;

/// The descriptor table, in [`Effect::ALL`] order.
const TABLE: [EffectInfo; 11] = [
    EffectInfo {
        effect: Effect::ViscousDamping,
        name: "viscous_damping",
        symbol: "β",
        si_suffix: "nms_per_rad",
        si_unit: "N·m·s/rad",
        cli_unit: "N·m·s/rad",
        cli: CliUnit::Si,
        cli_range: (0.0, 1e3),
        neutral: 0.0,
        kind: Kind::Dynamics,
        fit: |s| (0.05 * s.inertia_kgm2, 0.0, 50.0 * s.inertia_kgm2),
        draw: Draw { range: (0.05, 0.3), value: |u, _, s, _| u * s.inertia_kgm2 },
        draw_realistic: None,
        typical: Typical {
            measure: |v, s| v / s.inertia_kgm2,
            range: (0.0, 2.0),
            needs_geometry: false,
            measure_unit: "1/s of damping rate β/J",
            words: |_, rate, r, _| format!("damping rate β/J = {rate:.3} 1/s (plausible below {} 1/s for a pivot in air)", r.1),
        },
        lumped_candidate: true,
        plate_candidate: true,
        records: None,
        sensor: None,
        label: "viscous damping β",
        page_unit: ("N·m·s/rad", 1.0),
        description: "torque −β·φ̇",
    },
    EffectInfo {
        effect: Effect::CoulombFriction,
        name: "coulomb_friction",
        symbol: "τ_f",
        si_suffix: "nm",
        si_unit: "N·m",
        cli_unit: "N·m",
        cli: CliUnit::Si,
        cli_range: (0.0, 1e3),
        neutral: 0.0,
        kind: Kind::Dynamics,
        fit: |s| (1e-3 * s.gravity_stiffness_nm_per_rad, 0.0, 0.5 * s.gravity_stiffness_nm_per_rad),
        draw: Draw { range: (0.1, 0.5), value: |u, _, s, _| u.to_radians() * s.gravity_stiffness_nm_per_rad / 2.0 },
        // Encoder rigs and bearings: 0.3–3° per half-swing.
        draw_realistic: Some(Draw { range: (0.3, 3.0), value: |u, _, s, _| u.to_radians() * s.gravity_stiffness_nm_per_rad / 2.0 }),
        typical: Typical {
            measure: |v, s| (2.0 * v / s.gravity_stiffness_nm_per_rad).to_degrees(),
            // Real pivots with bearings and encoders lose 2–4° per half-swing.
            range: (0.0, 5.0),
            needs_geometry: false,
            measure_unit: "° lost per half-swing",
            words: |_, dec, r, _| format!("amplitude loss {dec:.3}° per half-swing from friction (plausible below {}°)", r.1),
        },
        lumped_candidate: true,
        plate_candidate: true,
        records: None,
        sensor: None,
        label: "pivot friction τ_f",
        page_unit: ("N·m", 1.0),
        description: "pivot friction torque −τ_f·sign φ̇, with true stick–slip (static = kinetic)",
    },
    EffectInfo {
        effect: Effect::HingeStiffness,
        name: "hinge_stiffness",
        symbol: "k_h",
        si_suffix: "nm_per_rad",
        si_unit: "N·m/rad",
        cli_unit: "N·m/rad",
        cli: CliUnit::Si,
        cli_range: (-1e4, 1e4),
        neutral: 0.0,
        kind: Kind::Dynamics,
        fit: |s| (0.02 * s.gravity_stiffness_nm_per_rad, -0.5 * s.gravity_stiffness_nm_per_rad, 10.0 * s.gravity_stiffness_nm_per_rad),
        draw: Draw { range: (0.03, 0.12), value: |u, _, s, _| u * s.gravity_stiffness_nm_per_rad },
        draw_realistic: None,
        typical: Typical {
            // Percent of gravity's stiffness.
            measure: |v, s| v / s.gravity_stiffness_nm_per_rad * 100.0,
            range: (-30.0, 30.0),
            needs_geometry: false,
            measure_unit: "% of gravity's m·g·L/2",
            // (+ 0.0 turns a −0.0 into 0.0, so a vanishing stiffness does not print as "-0.0 %")
            words: |_, pct, r, _| format!("hinge stiffness {:.1} % of gravity's m·g·L/2 (plausible below {} %)", (pct * 10.0).round() / 10.0 + 0.0, r.1),
        },
        lumped_candidate: true,
        plate_candidate: true,
        records: None,
        sensor: None,
        label: "hinge stiffness k_h",
        page_unit: ("N·m/rad", 1.0),
        description: "restoring torque −k_h·φ (e.g. the adhesive-tape hinge)",
    },
    EffectInfo {
        effect: Effect::AddedInertia,
        name: "added_inertia",
        symbol: "ΔJ",
        si_suffix: "kgm2",
        si_unit: "kg·m²",
        cli_unit: "kg·m²",
        cli: CliUnit::Si,
        cli_range: (-1e3, 1e3),
        neutral: 0.0,
        kind: Kind::Dynamics,
        fit: |s| (0.02 * s.inertia_kgm2, -0.5 * s.inertia_kgm2, 5.0 * s.inertia_kgm2),
        draw: Draw { range: (0.5, 1.5), value: |u, _, s, _| u * s.theoretical_added_inertia() },
        draw_realistic: None,
        typical: Typical {
            // Ratio to the flat-plate value.
            measure: |v, s| v / s.theoretical_added_inertia(),
            range: (0.3, 3.0),
            needs_geometry: true,
            measure_unit: "× the flat-plate value",
            words: |_, ratio, r, s| {
                format!("{ratio:.2} × the flat-plate value ρπB²L³/12 = {:.3e} kg·m² (plausible {}–{} ×)", s.theoretical_added_inertia(), r.0, r.1)
            },
        },
        lumped_candidate: false,
        plate_candidate: true,
        records: None,
        sensor: None,
        label: "added inertia ΔJ",
        page_unit: ("kg·m²", 1.0),
        description: "extra moment of inertia ΔJ (theory: ρπB²L³/12)",
    },
    EffectInfo {
        effect: Effect::AngleOffset,
        name: "angle_offset",
        symbol: "δ",
        si_suffix: "rad",
        si_unit: "rad",
        cli_unit: "deg",
        cli: CliUnit::Degrees,
        cli_range: (-90.0, 90.0),
        neutral: 0.0,
        kind: Kind::Observation,
        fit: |_| (0.01, -0.3, 0.3),
        draw: Draw { range: (0.5, 3.0), value: |u, sign, _, _| sign * u.to_radians() },
        draw_realistic: None,
        typical: Typical {
            measure: |v, _| v.to_degrees(),
            range: (-5.0, 5.0),
            needs_geometry: false,
            measure_unit: "° of sensor zero",
            words: |_, d, r, _| format!("sensor zero off by {d:.2}° (plausible below {}°)", r.1),
        },
        lumped_candidate: true,
        plate_candidate: true,
        records: None,
        sensor: Some(Observable::Angle),
        label: "sensor angle offset δ",
        page_unit: ("°", DEG_PER_RAD),
        description: "the sensor's zero: recorded φ = φ + δ",
    },
    EffectInfo {
        effect: Effect::TimeScale,
        name: "time_scale",
        symbol: "s",
        si_suffix: "ratio",
        si_unit: "1",
        cli_unit: "",
        cli: CliUnit::Si,
        cli_range: (0.5, 2.0),
        neutral: 1.0,
        kind: Kind::Observation,
        fit: |_| (0.01, 0.8, 1.25),
        draw: Draw { range: (0.01, 0.04), value: |u, sign, _, _| 1.0 + sign * u },
        draw_realistic: None,
        typical: Typical {
            // Percent off.
            measure: |v, _| (v - 1.0) * 100.0,
            range: (-5.0, 5.0),
            needs_geometry: false,
            measure_unit: "% clock error",
            words: |_, e, r, _| format!("clock {e:+.2} % off (plausible within ±{} %, e.g. a mislabelled frame rate)", r.1),
        },
        lumped_candidate: false,
        plate_candidate: true,
        records: None,
        sensor: None,
        label: "clock scale s",
        page_unit: ("(clock ratio)", 1.0),
        description: "clock / frame-rate error: recorded t = s·t",
    },
    EffectInfo {
        effect: Effect::PivotOffset,
        name: "pivot_offset",
        symbol: "d",
        si_suffix: "m",
        si_unit: "m",
        cli_unit: "m",
        cli: CliUnit::Si,
        cli_range: (0.0, 1e3),
        neutral: 0.0,
        kind: Kind::Dynamics,
        fit: |s| (0.01 * s.length_m, 0.0, 0.4 * s.length_m),
        draw: Draw { range: (0.03, 0.1), value: |u, _, s, _| u * s.length_m },
        draw_realistic: None,
        typical: Typical {
            // Percent of L.
            measure: |v, s| v / s.length_m * 100.0,
            range: (0.0, 20.0),
            needs_geometry: false,
            measure_unit: "% of L",
            words: |v, pct, r, _| format!("pivot {:.1} mm below the top edge, {pct:.1} % of L (plausible below {} %)", v * 1e3, r.1),
        },
        lumped_candidate: false,
        plate_candidate: true,
        records: None,
        sensor: None,
        label: "pivot below top edge d",
        page_unit: ("mm", 1e3),
        description: "pivot a distance d below the plate's top edge",
    },
    EffectInfo {
        effect: Effect::BackgroundDraft,
        name: "background_draft",
        symbol: "V_d",
        si_suffix: "m_s",
        si_unit: "m/s",
        cli_unit: "m/s",
        cli: CliUnit::Si,
        cli_range: (-500.0, 500.0),
        neutral: 0.0,
        kind: Kind::Dynamics,
        fit: |_| (0.1, -20.0, 20.0),
        draw: Draw { range: (0.3, 1.0), value: |u, _, _, _| u },
        draw_realistic: None,
        typical: Typical {
            measure: |v, _| v,
            range: (-2.0, 2.0),
            needs_geometry: false,
            measure_unit: "m/s of draft",
            words: |_, v, r, _| format!("steady draft of {v:.2} m/s (plausible below {} m/s indoors)", r.1),
        },
        lumped_candidate: false,
        plate_candidate: true,
        records: None,
        sensor: None,
        label: "background draft",
        page_unit: ("m/s", 1.0),
        description: "a steady draft added to V0",
    },
    EffectInfo {
        effect: Effect::ZeroDrift,
        name: "zero_drift",
        symbol: "ε",
        si_suffix: "rad_s",
        si_unit: "rad/s",
        cli_unit: "deg/s",
        cli: CliUnit::Degrees,
        cli_range: (-10.0, 10.0),
        neutral: 0.0,
        kind: Kind::Observation,
        fit: |_| (1e-4, -0.05, 0.05),
        // A total drift of 1–5° over the record.
        draw: Draw { range: (1.0, 5.0), value: |u, sign, _, record_s| sign * u.to_radians() / record_s },
        draw_realistic: None,
        typical: Typical {
            // deg/s.
            measure: |v, _| v.to_degrees(),
            // A camera or tracker drifting a few degrees over a short record (0.5°/s) is
            // unusual but seen; the records of minutes drift by 2–5°.
            range: (-0.5, 0.5),
            needs_geometry: false,
            measure_unit: "°/s of zero drift",
            words: |_, d, r, _| format!("sensor zero drifting by {d:+.4}°/s, {:+.2}° per minute (plausible below {}°/s)", d * 60.0, r.1),
        },
        lumped_candidate: true,
        plate_candidate: true,
        records: None,
        sensor: Some(Observable::Angle),
        label: "sensor zero drift ε",
        page_unit: ("°/s", DEG_PER_RAD),
        description: "the sensor's zero drifting: recorded φ = φ + ε·(t − t_start)",
    },
    EffectInfo {
        effect: Effect::GyroBias,
        name: "gyro_bias",
        symbol: "b_g",
        si_suffix: "rad_s",
        si_unit: "rad/s",
        cli_unit: "deg/s",
        cli: CliUnit::Degrees,
        cli_range: (-100.0, 100.0),
        neutral: 0.0,
        kind: Kind::Observation,
        fit: |_| (1e-3, -1.0, 1.0),
        // Phone gyroscopes: a zero-rate offset of 0.2–2°/s before calibration.
        draw: Draw { range: (0.2, 2.0), value: |u, sign, _, _| sign * u.to_radians() },
        draw_realistic: None,
        typical: Typical {
            // deg/s.
            measure: |v, _| v.to_degrees(),
            // MEMS gyroscopes are specified to a few °/s of zero-rate offset.
            range: (-5.0, 5.0),
            needs_geometry: false,
            measure_unit: "°/s of gyroscope bias",
            words: |_, d, r, _| format!("gyroscope bias {d:+.3}°/s (plausible below {}°/s)", r.1),
        },
        lumped_candidate: true,
        plate_candidate: true,
        records: None,
        sensor: Some(Observable::AngularVelocity),
        label: "gyroscope bias b_g",
        page_unit: ("°/s", DEG_PER_RAD),
        description: "a gyroscope's zero-rate offset: recorded φ̇ = φ̇ + b_g",
    },
    EffectInfo {
        effect: Effect::ConicalSwing,
        name: "conical_swing",
        symbol: "σ",
        si_suffix: "ratio2",
        si_unit: "1",
        cli_unit: "(b/a)²",
        cli: CliUnit::Si,
        cli_range: (0.0, 0.25),
        neutral: 0.0,
        kind: Kind::Observation,
        // σ = (b/a)²: 1 % across is 1e-4, 10 % is 0.01.
        fit: |_| (1e-4, 0.0, 0.04),
        // An ellipse 0.5–4 % as wide as long.
        draw: Draw { range: (0.005, 0.04), value: |u, _, _, _| u * u },
        draw_realistic: None,
        typical: Typical {
            // The axis ratio b/a, percent.
            measure: |v, _| v.max(0.0).sqrt() * 100.0,
            // A careful release stays within a few per cent; 10 % is a visibly oval swing.
            range: (0.0, 10.0),
            needs_geometry: false,
            measure_unit: "% minor/major axis",
            words: |_, pct, r, _| {
                format!("a conical swing: an ellipse {pct:.1} % as wide as long whose plane turns, seen from the side (plausible below {} %)", r.1)
            },
        },
        lumped_candidate: true,
        plate_candidate: false,
        records: Some(Observable::Angle),
        sensor: None,
        label: "conical swing σ = (b/a)²",
        page_unit: ("(b/a)²", 1.0),
        description: "a conical swing seen from the side: an ellipse of axis ratio √σ whose plane turns",
    },
];

impl Effect {
    /// All effects, in a fixed order (the CLI's, the JSON's and the page's).
    pub const ALL: [Effect; 11] = [
        Effect::ViscousDamping,
        Effect::CoulombFriction,
        Effect::HingeStiffness,
        Effect::AddedInertia,
        Effect::AngleOffset,
        Effect::TimeScale,
        Effect::PivotOffset,
        Effect::BackgroundDraft,
        Effect::ZeroDrift,
        Effect::GyroBias,
        Effect::ConicalSwing,
    ];

    /// Its row of the descriptor table.
    pub fn info(self) -> &'static EffectInfo {
        &TABLE[self as usize]
    }

    /// Its name.
    pub const fn name(self) -> &'static str {
        TABLE[self as usize].name
    }

    /// The JSON name of its fitted parameter, `{name}_{suffix}` (e.g. `viscous_damping_nms_per_rad`).
    pub fn param_name(self) -> String {
        format!("{}_{}", self.name(), self.info().si_suffix)
    }

    /// The effects a diagnosis of a record of `observable` tries (plate mode: all; lumped mode:
    /// those not absorbed into ω_n; only those a record of this kind can show).
    pub fn candidates(lumped: bool, observable: Observable) -> Vec<Effect> {
        Effect::ALL
            .into_iter()
            .filter(|e| if lumped { e.info().lumped_candidate } else { e.info().plate_candidate })
            .filter(|e| e.info().shows_in().is_none_or(|o| o == observable))
            .collect()
    }

    /// The names of all effects, comma-separated.
    pub fn names_list() -> String {
        Effect::ALL.map(Effect::name).join(", ")
    }
}

impl fmt::Display for Effect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not an effect.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownEffect(pub String);

impl fmt::Display for UnknownEffect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown effect '{}' (one of {})", self.0, Effect::names_list())
    }
}

impl std::error::Error for UnknownEffect {}

impl FromStr for Effect {
    type Err = UnknownEffect;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Effect::ALL.into_iter().find(|e| e.name() == s).ok_or_else(|| UnknownEffect(s.to_string()))
    }
}

/// Read from its name, through [`FromStr`]: one reading of a name, and in the page's wasm one
/// string path instead of serde's enum machinery.
impl<'de> Deserialize<'de> for Effect {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_in_enum_order_and_names_round_trip() {
        for (i, e) in Effect::ALL.into_iter().enumerate() {
            assert_eq!(e as usize, i);
            assert_eq!(e.info().effect, e, "row {i} of the table");
            assert_eq!(e.name().parse::<Effect>(), Ok(e));
            assert_eq!(serde_json::to_string(&e).unwrap(), format!("\"{}\"", e.name()));
            assert_eq!(serde_json::from_str::<Effect>(&format!("\"{}\"", e.name())).unwrap(), e);
            let (lo, hi) = e.info().cli_range;
            assert!(lo <= e.info().cli.from_si(e.info().neutral) && e.info().cli.from_si(e.info().neutral) <= hi);
        }
        let err = "magic".parse::<Effect>().unwrap_err().to_string();
        assert!(err.contains("unknown effect 'magic'") && err.contains("zero_drift") && err.contains("viscous_damping"), "{err}");
        assert_eq!(Effect::ZeroDrift.param_name(), "zero_drift_rad_s");
        assert_eq!(Effect::candidates(false, Observable::Angle).len(), Effect::ALL.len() - 2);
        assert_eq!(
            Effect::candidates(true, Observable::Angle),
            [Effect::ViscousDamping, Effect::CoulombFriction, Effect::HingeStiffness, Effect::AngleOffset, Effect::ZeroDrift, Effect::ConicalSwing]
        );
        assert_eq!(
            Effect::candidates(true, Observable::AngularVelocity),
            [Effect::ViscousDamping, Effect::CoulombFriction, Effect::HingeStiffness, Effect::GyroBias]
        );
    }
}
