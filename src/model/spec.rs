//! The small text form in which flows, controls and effects are written on the command line and in
//! the page's URL: `kind:key=value,key=value` (e.g. `harmonic:mean=10,amp=1,omega=1.12`).
//!
//! Hand-written: the grammar is one line, and a parser crate would add more than it saves. Every
//! error names the parameter, what was wrong and the valid range.

use std::fmt;

/// A parameter that is out of range or unreadable. Its message names the parameter and its range.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The parameter, as the user wrote it (`--mass`, `flow harmonic: omega`).
    pub param: String,
    /// What was given.
    pub given: String,
    /// What would be valid.
    pub expected: String,
}

impl ParamError {
    /// A new error for `param`.
    pub fn new(param: impl Into<String>, given: impl fmt::Display, expected: impl Into<String>) -> Self {
        ParamError { param: param.into(), given: given.to_string(), expected: expected.into() }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid {}: got {}, expected {}", self.param, self.given, self.expected)
    }
}

impl std::error::Error for ParamError {}

/// Check that `v` is finite and within [lo, hi] (inclusive flags as given).
pub fn check_range(param: &str, v: f64, lo: f64, lo_incl: bool, hi: f64, hi_incl: bool, unit: &str) -> Result<f64, ParamError> {
    let ok_lo = if lo_incl { v >= lo } else { v > lo };
    let ok_hi = if hi_incl { v <= hi } else { v < hi };
    if v.is_finite() && ok_lo && ok_hi {
        Ok(v)
    } else {
        let l = if lo_incl { '[' } else { '(' };
        let h = if hi_incl { ']' } else { ')' };
        let fmt_b = |b: f64| {
            if b.is_infinite() {
                if b > 0.0 { "∞".to_string() } else { "−∞".to_string() }
            } else if b != 0.0 && (b.abs() < 1e-3 || b.abs() >= 1e6) {
                format!("{b:e}")
            } else {
                format!("{b}")
            }
        };
        let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
        Err(ParamError::new(param, v, format!("a finite number in {l}{}, {}{h}{unit}", fmt_b(lo), fmt_b(hi))))
    }
}

/// A parsed `kind:key=value,…` spec.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// What the spec is of (`flow`, `control`), for messages.
    pub what: String,
    /// The kind before the colon, lower case.
    pub kind: String,
    /// The key=value pairs in order, keys lower case; a bare word has an empty value.
    pub pairs: Vec<(String, String)>,
    used: Vec<bool>,
}

impl Spec {
    /// Parse `text`; `what` names the option for messages (e.g. "--flow").
    pub fn parse(what: &str, text: &str) -> Result<Spec, ParamError> {
        let text = text.trim();
        let (kind, rest) = match text.split_once(':') {
            Some((k, r)) => (k.trim(), r.trim()),
            None => (text, ""),
        };
        if kind.is_empty() {
            return Err(ParamError::new(what, format!("'{text}'"), "kind:key=value,… (e.g. harmonic:mean=10,amp=1,omega=1.12)"));
        }
        let mut pairs = vec![];
        for item in rest.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (k, v) = match item.split_once('=') {
                Some((k, v)) => (k.trim(), v.trim()),
                None => (item, ""),
            };
            if k.is_empty() {
                return Err(ParamError::new(what, format!("'{item}'"), "key=value"));
            }
            let k = k.to_ascii_lowercase();
            if pairs.iter().any(|(p, _): &(String, String)| *p == k) {
                return Err(ParamError::new(format!("{what} {}", kind.to_ascii_lowercase()), format!("key '{k}' given twice"), "each key at most once"));
            }
            pairs.push((k, v.to_string()));
        }
        let used = vec![false; pairs.len()];
        Ok(Spec { what: what.to_string(), kind: kind.to_ascii_lowercase(), pairs, used })
    }

    fn name(&self, key: &str) -> String {
        format!("{} {}: {}", self.what, self.kind, key)
    }

    /// The raw value of `key`, marking it used.
    pub fn raw(&mut self, key: &str) -> Option<String> {
        let i = self.pairs.iter().position(|(k, _)| k == key)?;
        self.used[i] = true;
        Some(self.pairs[i].1.clone())
    }

    /// A number for `key` (default `default` when absent), checked against [lo, hi].
    pub fn num(&mut self, key: &str, default: Option<f64>, lo: f64, hi: f64, unit: &str) -> Result<f64, ParamError> {
        let name = self.name(key);
        match self.raw(key) {
            Some(v) => {
                let x: f64 = v.parse().map_err(|_| {
                    ParamError::new(&name, format!("'{v}'"), format!("a number{}", if unit.is_empty() { String::new() } else { format!(" in {unit}") }))
                })?;
                check_range(&name, x, lo, true, hi, true, unit)
            }
            None => default.ok_or_else(|| ParamError::new(&name, "nothing", format!("a value (key '{key}' is required)"))),
        }
    }

    /// A list of numbers for `key` separated by `;` or spaces.
    pub fn list(&mut self, key: &str) -> Result<Option<Vec<f64>>, ParamError> {
        let name = self.name(key);
        let Some(v) = self.raw(key) else { return Ok(None) };
        let mut out = vec![];
        for p in v.split([';', ' ']).filter(|s| !s.is_empty()) {
            let x: f64 = p.parse().map_err(|_| ParamError::new(&name, format!("'{p}'"), "numbers separated by ';'"))?;
            if !x.is_finite() {
                return Err(ParamError::new(&name, p, "finite numbers"));
            }
            out.push(x);
        }
        Ok(Some(out))
    }

    /// Fail on keys that nothing asked for (typos), listing the valid ones.
    pub fn finish(&self, valid: &[&str]) -> Result<(), ParamError> {
        for (i, (k, _)) in self.pairs.iter().enumerate() {
            if !self.used[i] {
                return Err(ParamError::new(format!("{} {}", self.what, self.kind), format!("unknown key '{k}'"), format!("one of: {}", valid.join(", "))));
            }
        }
        Ok(())
    }
}

/// Format a number compactly for a spec string (round-trips through `parse`).
pub fn fmt_num(x: f64) -> String {
    format!("{x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_kind_and_pairs() {
        let mut s = Spec::parse("--flow", "Harmonic: mean=10, amp=1,omega=1.12").unwrap();
        assert_eq!(s.kind, "harmonic");
        assert_eq!(s.num("mean", None, 0.0, 100.0, "m/s").unwrap(), 10.0);
        assert_eq!(s.num("phase", Some(0.0), -10.0, 10.0, "rad").unwrap(), 0.0);
        assert!(s.finish(&["mean", "amp", "omega", "phase"]).is_err(), "amp and omega were not used");
    }

    #[test]
    fn errors_name_the_parameter_and_range() {
        let mut s = Spec::parse("--flow", "constant:v=abc").unwrap();
        let e = s.num("v", None, 0.0, 100.0, "m/s").unwrap_err().to_string();
        assert!(e.contains("--flow constant: v") && e.contains("'abc'"), "{e}");
        let mut s = Spec::parse("--flow", "constant:v=1000").unwrap();
        let e = s.num("v", None, -100.0, 100.0, "m/s").unwrap_err().to_string();
        assert!(e.contains("[-100, 100] m/s"), "{e}");
        let e = check_range("--mass", -1.0, 0.0, false, f64::INFINITY, false, "kg").unwrap_err().to_string();
        assert_eq!(e, "invalid --mass: got -1, expected a finite number in (0, ∞) kg");
        assert!(check_range("--mass", f64::NAN, 0.0, false, 1.0, true, "kg").is_err());
    }
}
