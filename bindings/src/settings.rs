//! The page's model settings and their text form, the URL fragment
//! (`#L=0.4185&B=0.1&…&flow=harmonic:mean=10,amp=1,omega=1.12,phase=0&effect=viscous_damping=0.0001`).
//!
//! One codec, used both ways: the page's form is written into this form and parsed here, and a
//! link is parsed here on start. Flows, controls and effects use the core's compact spec strings
//! (`Flow::parse` / `Flow::to_spec`, `Control::parse`, `Effects::apply_spec`), so the URL reads
//! like the command line. Every value is validated by the core; an error names the URL key.
//!
//! | key      | meaning                         | unit       |
//! |----------|---------------------------------|------------|
//! | `L`      | plate length                    | m          |
//! | `B`      | plate width                     | m          |
//! | `m`      | plate mass                      | kg         |
//! | `rho`    | fluid density                   | kg/m³      |
//! | `C`      | interaction coefficient         | 1          |
//! | `g`      | gravity                         | m/s²       |
//! | `phi0`   | initial angle                   | deg        |
//! | `omega0` | initial angular velocity        | rad/s      |
//! | `t_end`  | end time                        | s          |
//! | `dt`     | output interval                 | s          |
//! | `rtol`   | integrator relative tolerance   | 1          |
//! | `flow`   | flow profile spec               | (spec)     |
//! | `c`      | spring                          | N·m/rad    |
//! | `b`      | generator                       | N·m·s/rad  |
//! | `control`| control law spec                | (spec)     |
//! | `torque` | fluid torque form `exact`/`paper` |          |
//! | `effect` | `name=value`, repeatable        | (effect's) |
//! | `cref`   | C of a second, dashed run (empty: none) | 1  |

use pendulum::model::{Control, EFFECT_NAMES, Effects, Flow, FluidTorque, Initial, ParamError, Params};
use pendulum::sim::{SimOptions, validate_initial};

/// The most samples one simulated run may have in the page (9 series × 8 B × 2·10⁶ ≈ 140 MB of
/// wasm memory, and every chart and the animation read them).
pub const MAX_PAGE_SAMPLES: usize = 2_000_000;

/// Everything that defines a simulated view.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    pub params: Params,
    /// Initial angle, degrees (kept in degrees so that the URL round-trips exactly).
    pub phi0_deg: f64,
    /// Initial angular velocity, rad/s.
    pub omega0_rad_s: f64,
    pub sim: SimOptions,
    /// Interaction coefficient of a second run drawn dashed for comparison (Fig. 2), if any.
    pub c_ref: Option<f64>,
}

impl Default for Settings {
    /// The paper's still-air case: inferred plate, C = 0.5, released from 29.7° at rest.
    fn default() -> Self {
        Settings {
            params: Params::default(),
            phi0_deg: round_decimals(Initial::default().phi_rad.to_degrees(), 9),
            omega0_rad_s: 0.0,
            sim: SimOptions { t_end_s: 20.0, dt_out_s: 0.002, ..SimOptions::default() },
            c_ref: None,
        }
    }
}

/// `x` rounded to `decimals` through decimal text (so 29.7° in radians comes back as 29.7).
fn round_decimals(x: f64, decimals: usize) -> f64 {
    format!("{x:.decimals$}").parse().unwrap_or(x)
}

/// A settings error: the URL key it belongs to and the core's message.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingsError {
    /// The URL/form key (`m`, `flow`, `effect`, …).
    pub key: String,
    pub message: String,
}

impl std::fmt::Display for SettingsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

fn err(key: &str, message: impl Into<String>) -> SettingsError {
    SettingsError { key: key.to_string(), message: message.into() }
}

/// The URL key a core parameter error belongs to (the core names parameters as CLI flags).
fn key_of(e: &ParamError) -> &'static str {
    let p = e.param.as_str();
    const MAP: [(&str, &str); 16] = [
        ("--length", "L"),
        ("--width", "B"),
        ("--mass", "m"),
        ("--density", "rho"),
        ("--interaction", "C"),
        ("--gravity", "g"),
        ("--spring", "c"),
        ("--damper", "b"),
        ("--control", "control"),
        ("--effect", "effect"),
        ("--t-end", "t_end"),
        ("--dt-out", "dt"),
        ("--rtol", "rtol"),
        ("--phi0-deg", "phi0"),
        ("--omega0", "omega0"),
        ("--flow", "flow"),
    ];
    if p.starts_with("flow") {
        return "flow";
    }
    MAP.iter().find(|(flag, _)| p.starts_with(flag)).map(|m| m.1).unwrap_or("settings")
}

/// `%XX` and `+` decoding of one query component (invalid escapes are kept as written).
pub fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'+' => out.push(b' '),
            b'%' if i + 2 < b.len() => {
                let hex = std::str::from_utf8(&b[i + 1..i + 3]).ok().and_then(|h| u8::from_str_radix(h, 16).ok());
                match hex {
                    Some(v) => {
                        out.push(v);
                        i += 2;
                    }
                    None => out.push(b'%'),
                }
            }
            c => out.push(c),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Escapes what may not stand in a URL fragment value; keeps `: , ; = .` readable.
pub fn percent_encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            'A'..='Z' | 'a'..='z' | '0'..='9' | '-' | '_' | '.' | '~' | ':' | ',' | ';' | '=' | '/' | '!' | '*' | '(' | ')' | '@' => out.push(c),
            _ => {
                let mut buf = [0u8; 4];
                for byte in c.encode_utf8(&mut buf).bytes() {
                    out.push_str(&format!("%{byte:02X}"));
                }
            }
        }
    }
    out
}

/// The `key=value` pairs of a query/fragment (leading `#` or `?` ignored, empty items skipped).
pub fn pairs(query: &str) -> Vec<(String, String)> {
    query
        .trim_start_matches(['#', '?'])
        .split('&')
        .filter(|s| !s.is_empty())
        .map(|item| match item.split_once('=') {
            Some((k, v)) => (percent_decode(k), percent_decode(v)),
            None => (percent_decode(item), String::new()),
        })
        .collect()
}

fn number(key: &str, v: &str) -> Result<f64, SettingsError> {
    let t = v.trim();
    t.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| err(key, format!("'{t}' is not a number")))
}

impl Settings {
    /// Apply one `key=value`; the value is checked here for form, and by [`Settings::validate`]
    /// for range.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), SettingsError> {
        let p = &mut self.params;
        let wrap = |e: ParamError| err(key, e.to_string());
        match key {
            "L" => p.length_m = number(key, value)?,
            "B" => p.width_m = number(key, value)?,
            "m" => p.mass_kg = number(key, value)?,
            "rho" => p.density_kg_m3 = number(key, value)?,
            "C" => p.interaction_c = number(key, value)?,
            "g" => p.gravity_m_s2 = number(key, value)?,
            "c" => p.spring_nm_per_rad = number(key, value)?,
            "b" => p.damper_nms_per_rad = number(key, value)?,
            "phi0" => self.phi0_deg = number(key, value)?,
            "omega0" => self.omega0_rad_s = number(key, value)?,
            "t_end" => self.sim.t_end_s = number(key, value)?,
            "dt" => self.sim.dt_out_s = number(key, value)?,
            "rtol" => self.sim.rtol = number(key, value)?,
            "flow" => p.flow = Flow::parse(value).map_err(wrap)?,
            "control" => p.control = Control::parse(value).map_err(wrap)?,
            "torque" => {
                p.fluid_torque = match value.trim() {
                    "exact" => FluidTorque::Exact,
                    "paper" | "paper_tip_sign" => FluidTorque::PaperTipSign,
                    o => return Err(err(key, format!("'{o}' is not a fluid-torque form: exact or paper"))),
                }
            }
            "effect" => {
                let (rho, b, l) = (p.density_kg_m3, p.width_m, p.length_m);
                p.effects.apply_spec(value, rho, b, l).map_err(wrap)?;
            }
            "cref" => {
                self.c_ref = if value.trim().is_empty() { None } else { Some(number(key, value)?) };
            }
            other => return Err(err(other, format!("unknown setting '{other}'"))),
        }
        Ok(())
    }

    /// Check everything the simulation will need; the error names the URL key.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let e = |e: ParamError| err(key_of(&e), e.to_string());
        self.params.validate().map_err(e)?;
        self.sim.validate().map_err(e)?;
        let samples = (self.sim.t_end_s / self.sim.dt_out_s).floor() + 1.0;
        if samples > MAX_PAGE_SAMPLES as f64 {
            return Err(err(
                "dt",
                format!(
                    "t_end / dt gives {samples:.0} samples; the page keeps at most {MAX_PAGE_SAMPLES} (memory and drawing): raise dt to at least {:.3e} s or shorten t_end",
                    self.sim.t_end_s / (MAX_PAGE_SAMPLES - 1) as f64
                ),
            ));
        }
        validate_initial(&self.initial()).map_err(e)?;
        if let Some(c) = self.c_ref {
            let p = Params { interaction_c: c, ..self.params.clone() };
            p.validate().map_err(|x| err("cref", x.to_string()))?;
        }
        Ok(())
    }

    /// The initial state.
    pub fn initial(&self) -> Initial {
        Initial { phi_rad: self.phi0_deg.to_radians(), omega_rad_s: self.omega0_rad_s }
    }

    /// Settings from a complete query/fragment, strictly: the first bad item is the error.
    /// Keys not given keep their defaults; effects start from none.
    pub fn from_query(query: &str) -> Result<Settings, SettingsError> {
        let mut s = Settings::default();
        for (k, v) in pairs(query) {
            s.set(&k, &v)?;
        }
        s.validate()?;
        Ok(s)
    }

    /// Settings from a link, leniently: every bad item is reported and left at its default, the
    /// rest is used (so one typo in a shared link does not lose the whole view).
    pub fn from_query_lenient(query: &str) -> (Settings, Vec<SettingsError>) {
        let mut s = Settings::default();
        let mut errors = Vec::new();
        for (k, v) in pairs(query) {
            let before = s.clone();
            if let Err(e) = s.set(&k, &v).and_then(|_| s.validate()) {
                errors.push(e);
                s = before;
            }
        }
        (s, errors)
    }

    /// The fragment form (without `#`), every key written, effects only when present.
    pub fn to_query(&self) -> String {
        let p = &self.params;
        let torque = match p.fluid_torque {
            FluidTorque::Exact => "exact",
            FluidTorque::PaperTipSign => "paper",
        };
        let mut items: Vec<(&str, String)> = vec![
            ("L", p.length_m.to_string()),
            ("B", p.width_m.to_string()),
            ("m", p.mass_kg.to_string()),
            ("rho", p.density_kg_m3.to_string()),
            ("C", p.interaction_c.to_string()),
            ("g", p.gravity_m_s2.to_string()),
            ("phi0", self.phi0_deg.to_string()),
            ("omega0", self.omega0_rad_s.to_string()),
            ("t_end", self.sim.t_end_s.to_string()),
            ("dt", self.sim.dt_out_s.to_string()),
            ("rtol", self.sim.rtol.to_string()),
            ("flow", p.flow.to_spec()),
            ("c", p.spring_nm_per_rad.to_string()),
            ("b", p.damper_nms_per_rad.to_string()),
            ("control", p.control.to_spec()),
            ("torque", torque.to_string()),
        ];
        for e in effect_specs(&p.effects) {
            items.push(("effect", e));
        }
        if let Some(c) = self.c_ref {
            items.push(("cref", c.to_string()));
        }
        items.iter().map(|(k, v)| format!("{k}={}", percent_encode(v))).collect::<Vec<_>>().join("&")
    }
}

/// Active effects as `name=value`, in [`EFFECT_NAMES`] order.
fn effect_specs(e: &Effects) -> Vec<String> {
    let specs = e.to_specs();
    debug_assert!(specs.iter().all(|s| EFFECT_NAMES.iter().any(|n| s.starts_with(n))));
    specs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_round_trips() {
        let s = Settings::default();
        assert_eq!(s.phi0_deg, 29.7);
        let q = s.to_query();
        assert!(q.starts_with("L=0.4185&B=0.1&m=0.0498&rho=1.2&C=0.5&g=9.81&phi0=29.7"), "{q}");
        assert_eq!(Settings::from_query(&q).unwrap(), s);
    }

    #[test]
    fn specs_round_trip() {
        let q = "flow=harmonic:mean=10,amp=1,omega=1.12&c=0.5&b=0.05&effect=viscous_damping=1e-4&effect=angle_offset=2&control=omega:b_off=0&torque=paper&cref=0.25";
        let s = Settings::from_query(q).unwrap();
        assert_eq!(s.params.spring_nm_per_rad, 0.5);
        assert_eq!(s.params.fluid_torque, FluidTorque::PaperTipSign);
        assert_eq!(s.c_ref, Some(0.25));
        let again = Settings::from_query(&s.to_query()).unwrap();
        assert_eq!(again.to_query(), s.to_query());
        assert!(s.to_query().contains("effect=viscous_damping=0.0001&effect=angle_offset=2"), "{}", s.to_query());
    }

    #[test]
    fn errors_name_the_key() {
        assert_eq!(Settings::from_query("m=-1").unwrap_err().key, "m");
        assert_eq!(Settings::from_query("m=abc").unwrap_err().key, "m");
        assert_eq!(Settings::from_query("flow=harmonic:mean=10").unwrap_err().key, "flow");
        assert_eq!(Settings::from_query("dt=0").unwrap_err().key, "dt");
        assert_eq!(Settings::from_query("phi0=400").unwrap_err().key, "phi0");
        assert_eq!(Settings::from_query("effect=magic=1").unwrap_err().key, "effect");
        assert_eq!(Settings::from_query("zzz=1").unwrap_err().key, "zzz");
        let e = Settings::from_query("t_end=3000&dt=0.001").unwrap_err();
        assert!(e.key == "dt" && e.message.contains("at most 2000000"), "{e}");
        let e = Settings::from_query("L=0").unwrap_err();
        assert!(e.message.contains("--length") && e.message.contains("(0, 100]"), "{e}");
    }

    #[test]
    fn lenient_keeps_the_good_items() {
        let (s, errs) = Settings::from_query_lenient("#L=0.3&m=oops&flow=constant:v=5&zzz=1");
        assert_eq!(s.params.length_m, 0.3);
        assert_eq!(s.params.mass_kg, Params::default().mass_kg);
        assert_eq!(s.params.flow, Flow::Constant { v_m_s: 5.0 });
        assert_eq!(errs.iter().map(|e| e.key.as_str()).collect::<Vec<_>>(), ["m", "zzz"]);
    }

    #[test]
    fn percent_coding() {
        assert_eq!(percent_decode("a%20b+c%3D"), "a b c=");
        assert_eq!(percent_decode("100%"), "100%");
        assert_eq!(percent_decode("%zz"), "%zz");
        assert_eq!(percent_encode("poly:amps=1;2 3&x#"), "poly:amps=1;2%203%26x%23");
        assert_eq!(pairs("?a=1&&b=x=y"), vec![("a".into(), "1".into()), ("b".into(), "x=y".into())]);
    }
}
