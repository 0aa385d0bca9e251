//! What a column holds, read from its name and unit.
//!
//! Names are translated by phyphox and abbreviated by everyone, so the unit decides first; the name
//! words are a second opinion. All matching is on lower-cased tokens (runs of letters and digits,
//! Greek included), never on substrings, so "Angular Velocity" is not an "angle".

use super::AngleUnit;

/// What a unit string means.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum UnitKind {
    /// A time unit with its factor to seconds and canonical label.
    Time(f64, &'static str),
    Angle(AngleUnit),
    /// Anything per time (rad/s, °/s, m/s, rpm, 1/s²): a rate, never an angle or a time.
    Rate,
    Counts,
    Length,
    Unknown,
}

/// What a column holds.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Kind {
    /// A time column; `None` when no unit was given (seconds are then assumed).
    Time(Option<(f64, &'static str)>),
    /// An angle; `named` when the name (not only the unit) says angle.
    Angle {
        unit: Option<AngleUnit>,
        named: bool,
    },
    /// Angular velocity or acceleration (ω, α, rad/s, °/s).
    AngularRate,
    /// Encoder counts or pulses: an angle in unknown steps.
    Counts,
    X,
    Y,
    /// A fit residual, uncertainty and the like: names an angle unit but is not a measurement.
    Derived,
    /// A tracker's per-point quality, 0 (lost) to 1, named `quality` with no unit (the layout
    /// `t_s,x_px,y_px,phi_deg,quality` of `pendulum track` and the page's video tracker): rows
    /// below [`super::TRACK_DOUBTFUL_BELOW`] are skipped.
    Quality,
    Other,
}

/// One column as understood.
#[derive(Clone, Debug)]
pub(crate) struct Column {
    /// Name as read (trimmed; an Excel text-marker `'` removed).
    pub name: String,
    /// Unit text as found (parentheses, brackets, a units line, or a name suffix), if any.
    pub unit: Option<String>,
    pub kind: Kind,
    /// Named with a Greek θ/φ/ϕ and no unit: Tracker writes those in degrees.
    pub greek_no_unit: bool,
}

pub(crate) fn unit_kind(unit: &str) -> UnitKind {
    let u: String = lower(unit.trim()).chars().filter(|c| !c.is_whitespace()).collect();
    if u.is_empty() {
        return UnitKind::Unknown;
    }
    if u.contains("/s") || u.contains("/min") || u.contains("/h") || u.contains("s^-1") || u.contains("s⁻¹") || u == "rpm" || u == "hz" {
        return UnitKind::Rate;
    }
    match u.as_str() {
        "s" | "sec" | "secs" | "second" | "seconds" => UnitKind::Time(1.0, "s"),
        "ms" | "msec" | "millisecond" | "milliseconds" => UnitKind::Time(1e-3, "ms"),
        "us" | "µs" | "μs" | "usec" | "microsecond" | "microseconds" => UnitKind::Time(1e-6, "µs"),
        "ns" | "nanosecond" | "nanoseconds" => UnitKind::Time(1e-9, "ns"),
        "min" => UnitKind::Time(60.0, "min"),
        "rad" | "radian" | "radians" => UnitKind::Angle(AngleUnit::Rad),
        "deg" | "degree" | "degrees" | "°" | "º" | "grad" | "grd" => {
            // "grad" is German for degree (Grad), not gon, in the exports seen.
            UnitKind::Angle(AngleUnit::Deg)
        }
        "counts" | "count" | "cnt" | "cnts" | "pulses" | "pulse" | "ticks" | "tick" | "steps" | "step" | "increments" | "inc" => UnitKind::Counts,
        "m" | "cm" | "mm" | "km" | "in" | "ft" | "px" | "pix" | "pixel" | "pixels" => UnitKind::Length,
        _ => UnitKind::Unknown,
    }
}

/// An angular velocity unit: its factor to rad/s and its label (`rad/s` → 1, `°/s` or `deg/s` →
/// π/180, `rpm` → 2π/60, `rev/s` → 2π). `None` for anything else (m/s², rad/s², …).
pub(crate) fn angular_velocity_unit(unit: &str) -> Option<(f64, &'static str)> {
    let u: String = lower(unit.trim()).chars().filter(|c| !c.is_whitespace()).collect();
    match u.as_str() {
        "rad/s" | "rad/sec" | "rads^-1" | "rads⁻¹" | "rad·s⁻¹" => Some((1.0, "rad/s")),
        "°/s" | "º/s" | "deg/s" | "deg/sec" | "degrees/s" | "°s^-1" | "°·s⁻¹" => Some((std::f64::consts::PI / 180.0, "°/s")),
        "rpm" | "rev/min" => Some((2.0 * std::f64::consts::PI / 60.0, "rpm")),
        "rev/s" | "rps" => Some((2.0 * std::f64::consts::PI, "rev/s")),
        _ => None,
    }
}

/// Name words of a magnitude (phyphox's `Absolute (rad/s)`): never a signed axis.
const MAGNITUDE_WORDS: &[&str] = &["absolute", "absolut", "abs", "magnitude", "norm", "betrag", "total", "resultant", "módulo", "modulo", "norme"];
/// Name words of an angular velocity given without a unit.
const OMEGA_WORDS: &[&str] = &["ω", "omega", "gyro", "gyroscope", "rotation", "drehrate", "gyroskop"];

/// For an angular-rate column: `Some(factor to rad/s, unit label, magnitude)` when it is an
/// angular velocity (by unit, or by name with no unit: then `None` as the factor), `None` for
/// other rates (accelerations, speeds, angular accelerations).
pub(crate) fn angular_velocity(c: &Column) -> Option<(Option<(f64, &'static str)>, bool)> {
    if c.kind != Kind::AngularRate {
        return None;
    }
    let toks = tokens(&c.name);
    let magnitude = toks.iter().any(|t| MAGNITUDE_WORDS.contains(&t.as_str()));
    match c.unit.as_deref() {
        Some(u) if unit_kind(u) != UnitKind::Unknown || u.contains('/') => angular_velocity_unit(u).map(|f| (Some(f), magnitude)),
        _ if toks.iter().any(|t| OMEGA_WORDS.contains(&t.as_str())) => Some((None, magnitude)),
        _ => None,
    }
}

/// Lower case for matching names and units: the capitals of ASCII, Latin-1, Latin Extended-A,
/// Greek and Cyrillic (the scripts of the words matched: "Módulo", "KĄT", "Θ", "ВРЕМЯ"), every
/// other character as it is. Written out because `str::to_lowercase` brings all of Unicode's
/// case tables into the page's wasm (8 KB of its gzipped size budget, with plotters' family
/// parsing: see `plot::theme::FAMILY`) for letters no word here holds;
/// `lower_matches_unicode_in_its_scripts` checks it against the standard one.
pub(crate) fn lower(s: &str) -> String {
    s.chars()
        .map(|c| {
            let u = c as u32;
            let to = match u {
                0x130 => u32::from(b'i'),
                0x41..=0x5A | 0xC0..=0xD6 | 0xD8..=0xDE | 0x391..=0x3A1 | 0x3A3..=0x3AB | 0x410..=0x42F => u + 32,
                0x400..=0x40F => u + 80,
                0x100..=0x137 | 0x14A..=0x177 if u.is_multiple_of(2) => u + 1,
                0x139..=0x148 | 0x179..=0x17E if !u.is_multiple_of(2) => u + 1,
                0x178 => 0xFF,
                _ => u,
            };
            char::from_u32(to).unwrap_or(c)
        })
        .collect()
}

/// Lower-cased tokens: runs of alphanumeric characters (θ, φ, ω, µ count as letters).
pub(crate) fn tokens(s: &str) -> Vec<String> {
    lower(s).split(|c: char| !c.is_alphanumeric()).filter(|t| !t.is_empty()).map(str::to_owned).collect()
}

/// The unit in the last bracket group that holds a known unit: `Time (s)`, `Angle [deg]`,
/// `Angle (rad) Run #1`; failing that the last group's text, whatever it is.
fn bracket_unit(name: &str) -> Option<String> {
    let mut groups = Vec::new();
    let mut open: Option<(char, usize)> = None;
    for (i, c) in name.char_indices() {
        match (c, open) {
            ('(' | '[', _) => open = Some((if c == '(' { ')' } else { ']' }, i + 1)),
            (')' | ']', Some((close, start))) if c == close => {
                if let Some(g) = name.get(start..i) {
                    groups.push(g.trim().to_owned());
                }
                open = None;
            }
            _ => {}
        }
    }
    let known = groups.iter().rev().find(|g| unit_kind(g) != UnitKind::Unknown);
    // An unknown group counts as a unit only when it ends the name (`Position (px²)`), not `f(2) x`.
    let ends = name.trim_end().ends_with([')', ']']);
    known.or(groups.last().filter(|_| ends)).cloned().filter(|g| !g.is_empty())
}

/// A unit written as a name suffix: `t_s`, `t_ms`, `time_us`, `phi_deg`, `angle_rad`,
/// `t_s_nominal`, `omega_rad_s` (a rate).
fn suffix_unit(toks: &[String]) -> Option<String> {
    let rest = toks.get(1..)?;
    for (i, t) in rest.iter().enumerate() {
        match unit_kind(t) {
            UnitKind::Angle(_) => {
                // `rad_s`, `deg_per_s`: a rate.
                let next = rest.get(i + 1).map(String::as_str);
                let next2 = rest.get(i + 2).map(String::as_str);
                if matches!(next, Some("s" | "sec")) || (next == Some("per") && matches!(next2, Some("s" | "sec" | "second"))) {
                    return Some(format!("{t}/s"));
                }
                return Some(t.clone());
            }
            UnitKind::Time(..) | UnitKind::Counts => return Some(t.clone()),
            _ => {}
        }
    }
    None
}

const TIME_WORDS: &[&str] = &["t", "time", "zeit", "temps", "tiempo", "tempo", "czas", "tijd", "tid", "aika", "время", "timestamp"];
const ANGLE_WORDS: &[&str] =
    &["θ", "ϑ", "theta", "phi", "φ", "ϕ", "angle", "winkel", "angulo", "ángulo", "angolo", "ângulo", "hoek", "kąt", "tilt", "inclination", "neigung"];
const RATE_WORDS: &[&str] = &["ω", "omega", "α", "alpha", "velocity", "vel", "speed", "rate", "gyro", "gyroscope", "acceleration", "accel", "geschwindigkeit"];
const COUNT_WORDS: &[&str] = &["counts", "count", "pulses", "pulse", "ticks", "encoder", "cnt"];
const QUALITY_WORDS: &[&str] = &["quality", "confidence"];
const DERIVED_WORDS: &[&str] = &["residual", "residuals", "fit", "fitted", "model", "error", "err", "uncertainty", "sigma", "std", "stddev"];

/// Classifies a column from its name, an optional unit from a separate units line, and further
/// names for the same column (Logger Pro short names).
pub(crate) fn classify(name: &str, units_line: Option<&str>, other_names: &[&str]) -> Column {
    let mut toks = tokens(name);
    let first = toks.first().cloned();
    for n in other_names {
        toks.extend(tokens(n));
    }
    let unit = units_line
        .map(str::trim)
        .filter(|u| !u.is_empty())
        .map(str::to_owned)
        .or_else(|| bracket_unit(name))
        .or_else(|| other_names.iter().find_map(|n| bracket_unit(n)))
        .or_else(|| suffix_unit(&tokens(name)));
    let uk = unit.as_deref().map_or(UnitKind::Unknown, unit_kind);
    let has = |words: &[&str]| toks.iter().any(|t| words.contains(&t.as_str()));
    let named_angle = has(ANGLE_WORDS) || name.contains('°');
    let kind = if uk == UnitKind::Rate || has(RATE_WORDS) {
        Kind::AngularRate
    } else if uk == UnitKind::Counts || (has(COUNT_WORDS) && !matches!(uk, UnitKind::Angle(_))) {
        Kind::Counts
    } else if let UnitKind::Time(f, label) = uk {
        Kind::Time(Some((f, label)))
    } else if first.as_deref().is_some_and(|f| TIME_WORDS.contains(&f)) || has(&["time", "zeit"]) {
        Kind::Time(None)
    } else if has(DERIVED_WORDS) {
        Kind::Derived
    } else if unit.is_none() && has(QUALITY_WORDS) {
        Kind::Quality
    } else if let UnitKind::Angle(u) = uk {
        Kind::Angle { unit: Some(u), named: named_angle }
    } else if named_angle {
        Kind::Angle { unit: None, named: true }
    } else if matches!(uk, UnitKind::Length | UnitKind::Unknown) && first.as_deref() == Some("x") {
        Kind::X
    } else if matches!(uk, UnitKind::Length | UnitKind::Unknown) && first.as_deref() == Some("y") {
        Kind::Y
    } else {
        Kind::Other
    };
    let greek_no_unit = unit.is_none() && name.chars().any(|c| matches!(c, 'θ' | 'ϑ' | 'φ' | 'ϕ'));
    Column { name: name.to_owned(), unit, kind, greek_no_unit }
}

/// True when every non-empty field is a known unit (a Logger Pro units line).
pub(crate) fn is_units_line(fields: &[String]) -> bool {
    let mut any = false;
    for f in fields {
        if f.trim().is_empty() {
            continue;
        }
        if unit_kind(f) == UnitKind::Unknown {
            return false;
        }
        any = true;
    }
    any
}

#[cfg(test)]
mod tests {
    /// The written-out lower case agrees with Unicode's on every letter of the scripts it covers.
    #[test]
    fn lower_matches_unicode_in_its_scripts() {
        for u in (0x20..0x250).chain(0x370..0x400).chain(0x400..0x460) {
            let Some(c) = char::from_u32(u) else { continue };
            let s = c.to_string();
            if u == 0x130 || (0x370..0x391).contains(&u) || (0x3CF..0x400).contains(&u) || (0x180..0x250).contains(&u) {
                continue; // İ (i and a combining dot in Unicode; 'i' here) and the rare Greek and Latin letters (left as they are)
            }
            assert_eq!(super::lower(&s), s.to_lowercase(), "U+{u:04X} {c}");
        }
        assert_eq!(super::lower("Módulo KĄT Θ ВРЕМЯ Ω"), "módulo kąt θ время ω");
    }

    use super::*;

    fn kind(name: &str) -> Kind {
        classify(name, None, &[]).kind
    }

    #[test]
    fn time_columns() {
        assert_eq!(kind("Time (s)"), Kind::Time(Some((1.0, "s"))));
        assert_eq!(kind("t_ms"), Kind::Time(Some((1e-3, "ms"))));
        assert_eq!(kind("time_us"), Kind::Time(Some((1e-6, "µs"))));
        assert_eq!(kind("t_s_nominal"), Kind::Time(Some((1.0, "s"))));
        assert_eq!(kind("Zeit (s)"), Kind::Time(Some((1.0, "s"))));
        assert_eq!(kind("\"Time (s) Run #1\""), Kind::Time(Some((1.0, "s"))));
        assert_eq!(kind("Run 1: Time (s)"), Kind::Time(Some((1.0, "s"))));
        assert_eq!(kind("Latest: Time (s)"), Kind::Time(Some((1.0, "s"))));
        assert_eq!(kind("t"), Kind::Time(None));
        assert_eq!(kind("Time [µs]"), Kind::Time(Some((1e-6, "µs"))));
    }

    #[test]
    fn angle_columns() {
        assert_eq!(kind("Angle [deg]"), Kind::Angle { unit: Some(AngleUnit::Deg), named: true });
        assert_eq!(kind("Angle (°)"), Kind::Angle { unit: Some(AngleUnit::Deg), named: true });
        assert_eq!(kind("phi_deg"), Kind::Angle { unit: Some(AngleUnit::Deg), named: true });
        assert_eq!(kind("angle_rad"), Kind::Angle { unit: Some(AngleUnit::Rad), named: true });
        assert_eq!(kind("Angle (rad) Run #1"), Kind::Angle { unit: Some(AngleUnit::Rad), named: true });
        assert_eq!(kind("Run 1: Angle (°)"), Kind::Angle { unit: Some(AngleUnit::Deg), named: true });
        assert_eq!(kind("θ"), Kind::Angle { unit: None, named: true });
        assert!(classify("θ", None, &[]).greek_no_unit);
        assert_eq!(kind("theta"), Kind::Angle { unit: None, named: true });
        assert_eq!(kind("Tilt up/down (deg)"), Kind::Angle { unit: Some(AngleUnit::Deg), named: true });
        assert_eq!(kind("Pos (deg)"), Kind::Angle { unit: Some(AngleUnit::Deg), named: false });
        assert_eq!(kind("angle_deg_reported"), Kind::Angle { unit: Some(AngleUnit::Deg), named: true });
    }

    #[test]
    fn not_angles() {
        assert_eq!(kind("Rotation x (rad/s)"), Kind::AngularRate);
        assert_eq!(kind("Angular Velocity (rad/s) Run #1"), Kind::AngularRate);
        assert_eq!(kind("ω"), Kind::AngularRate);
        assert_eq!(kind("α"), Kind::AngularRate);
        assert_eq!(kind("omega_rad_s"), Kind::AngularRate);
        assert_eq!(kind("Absolute (rad/s)"), Kind::AngularRate);
        assert_eq!(kind("fit_residual_rad"), Kind::Derived);
        assert_eq!(kind("counts"), Kind::Counts);
        assert_eq!(kind("Position (pulses)"), Kind::Counts);
        assert_eq!(kind("x"), Kind::X);
        assert_eq!(kind("y (m)"), Kind::Y);
        assert_eq!(kind("v_{x}"), Kind::Other);
        assert_eq!(kind("quality"), Kind::Quality);
        assert_eq!(kind("Track quality"), Kind::Quality);
        assert_eq!(kind("quality (deg)"), Kind::Angle { unit: Some(AngleUnit::Deg), named: false });
    }

    #[test]
    fn angular_velocities() {
        let av = |name: &str| angular_velocity(&classify(name, None, &[]));
        assert_eq!(av("Gyroscope x (rad/s)"), Some((Some((1.0, "rad/s")), false)));
        assert_eq!(av("Absolute (rad/s)"), Some((Some((1.0, "rad/s")), true)));
        assert!(av("Angular Velocity (°/s)").is_some_and(|(f, _)| f.is_some_and(|f| (f.0 - 1f64.to_radians()).abs() < 1e-15)));
        assert_eq!(av("ω"), Some((None, false)));
        assert_eq!(av("Acceleration x (m/s^2)"), None);
        assert_eq!(av("α (rad/s²)"), None);
        assert_eq!(av("Time (s)"), None);
    }

    #[test]
    fn units_line() {
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert!(is_units_line(&s(&["s", "°", "°/s"])));
        assert!(!is_units_line(&s(&["t", "θ"])));
        assert!(!is_units_line(&s(&["", ""])));
        let c = classify("Angle", Some("°"), &["θ"]);
        assert_eq!(c.kind, Kind::Angle { unit: Some(AngleUnit::Deg), named: true });
        assert_eq!(c.unit.as_deref(), Some("°"));
    }
}
