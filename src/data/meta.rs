//! Settings written above the data: a line of keys over a line of values
//! (`trigger_start_deg, sample_rate, duration_sec` / `45, 1000, 5`, an Arduino logger), or
//! `key: value` / `key = value` lines (`Sample rate: 1000 Hz`, `dt = 0.01 s`). The one thing used
//! from them is the sampling rate (or interval), for a record with no time column; a duration is
//! checked against it.

use super::columns::tokens;
use super::sniff::{self, Cell, LineKind};

/// One setting: `key`, its number and the unit written after it ("" if none).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Entry {
    pub key: String,
    pub value: f64,
    pub unit: String,
    /// 1-based line of the value.
    pub line: usize,
}

/// The settings found, and which preamble lines held them.
#[derive(Clone, Debug, Default)]
pub(crate) struct Meta {
    pub entries: Vec<Entry>,
    /// 1-based lines that were settings (keys and values).
    pub lines: Vec<usize>,
}

/// The sampling rate a setting gives.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Rate {
    /// Samples per second, Hz.
    pub hz: f64,
    /// The setting as written, e.g. `sample_rate = 1000` or `dt = 10 ms`.
    pub said: String,
    pub line: usize,
}

/// Splits a settings line at its delimiter: the first of tab, semicolon, comma it holds, else
/// runs of whitespace. Fields trimmed; trailing empty fields dropped.
pub(crate) fn rough_split(line: &str) -> Vec<&str> {
    let mut out: Vec<&str> = match ['\t', ';', ','].into_iter().find(|&d| line.contains(d)) {
        Some(d) => line.split(d).map(str::trim).collect(),
        None => line.split_whitespace().collect(),
    };
    while out.last().is_some_and(|f| f.is_empty()) {
        out.pop();
    }
    out
}

fn is_number(s: &str) -> bool {
    matches!(sniff::parse_cell(s, false), Cell::Value(_))
}

/// True when `values` (a numeric line) is the line of values under the line of keys `keys`, not
/// the first data row: as many fields as keys (at least two), every key text and every value a
/// number, and the data lines below (`below`: their field counts) all of one other width.
pub(crate) fn is_values_line(keys: &str, values: &str, below: &[usize]) -> bool {
    let k = rough_split(keys);
    let v = rough_split(values);
    let Some(&w) = below.first() else { return false };
    k.len() >= 2
        && k.len() == v.len()
        && k.iter().all(|f| !f.is_empty() && !is_number(f))
        && v.iter().all(|f| is_number(f))
        && below.iter().all(|&b| b == w)
        && w != v.len()
}

/// Field count of a data line as [`rough_split`] sees it.
pub(crate) fn rough_width(line: &str) -> usize {
    rough_split(line).len()
}

/// `key: value unit` or `key = value unit`, the value a number and the unit a word (`Hz`, `ms`,
/// `°`, `deg/s`) or nothing.
fn key_value(line: &str) -> Option<(String, f64, String)> {
    let i = line.find([':', '='])?;
    let key = line.get(..i)?.trim().trim_start_matches(['#', '%', ';', '/', '*', ' ']).trim();
    let rest = line.get(i + 1..)?.trim().trim_start_matches(['=', ':']).trim();
    if key.is_empty() || !key.chars().any(char::is_alphabetic) || key.len() > 60 {
        return None;
    }
    let (num, unit) = match rest.find(char::is_whitespace) {
        Some(j) => (rest.get(..j)?, rest.get(j..)?.trim()),
        None => {
            // `1000Hz`: the number then letters.
            let j = rest.find(|c: char| c.is_alphabetic() || c == '°' || c == 'µ').unwrap_or(rest.len());
            (rest.get(..j)?, rest.get(j..)?)
        }
    };
    let Cell::Value(v) = sniff::parse_cell(num, false) else { return None };
    if !unit.chars().all(|c| c.is_alphabetic() || matches!(c, '/' | '°' | '%' | '^' | '-' | '²' | '⁻' | '¹')) {
        return None;
    }
    Some((key.to_owned(), v, unit.to_owned()))
}

impl Meta {
    /// Reads the settings among the preamble lines ((1-based line, text), in order).
    pub(crate) fn parse(preamble: &[(usize, &str)]) -> Meta {
        let mut m = Meta::default();
        let mut i = 0usize;
        while let Some(&(ln, line)) = preamble.get(i) {
            if let Some(&(vln, vline)) = preamble.get(i + 1)
                && sniff::classify_line(line) == LineKind::Text
                && sniff::classify_line(vline) == LineKind::Numeric
            {
                let k = rough_split(line);
                let v = rough_split(vline);
                if k.len() == v.len() && k.iter().all(|f| !f.is_empty() && !is_number(f)) {
                    for (key, val) in k.iter().zip(&v) {
                        if let Cell::Value(value) = sniff::parse_cell(val, false) {
                            m.entries.push(Entry { key: (*key).to_owned(), value, unit: String::new(), line: vln });
                        }
                    }
                    m.lines.extend([ln, vln]);
                    i += 2;
                    continue;
                }
            }
            if let Some((key, value, unit)) = key_value(line) {
                m.entries.push(Entry { key, value, unit, line: ln });
                m.lines.push(ln);
            }
            i += 1;
        }
        m
    }

    /// The sampling rate: a key naming a rate or frequency (`sample_rate`, `Sampling frequency`,
    /// `fs`, `rate_hz`; Hz, or kHz when the unit or key says so), or an interval (`dt`,
    /// `sample_interval`, `time_step`; s, or ms / µs when the unit or key says so). Only positive,
    /// finite values count.
    pub(crate) fn sample_rate(&self) -> Option<Rate> {
        for e in &self.entries {
            let mut toks = tokens(&e.key);
            toks.extend(tokens(&e.unit));
            let has = |w: &[&str]| toks.iter().any(|t| w.contains(&t.as_str()));
            let said = if e.unit.is_empty() { format!("{} = {}", e.key, e.value) } else { format!("{} = {} {}", e.key, e.value, e.unit) };
            if !(e.value > 0.0 && e.value.is_finite()) {
                continue;
            }
            let rate = has(&["rate", "samplerate", "samplingrate", "fs", "frequency", "freq", "sps", "hz", "khz", "samplerate_hz"]);
            let interval = has(&["dt", "interval", "timestep", "samplinginterval", "sampleinterval"])
                || (has(&["time", "sample", "sampling"]) && has(&["step", "period"]));
            if rate && !interval {
                let f = if has(&["khz"]) { 1e3 } else { 1.0 };
                return Some(Rate { hz: e.value * f, said, line: e.line });
            }
            if interval {
                let f = if has(&["ms", "msec"]) {
                    1e-3
                } else if has(&["us", "µs", "μs", "usec"]) {
                    1e-6
                } else {
                    1.0
                };
                return Some(Rate { hz: 1.0 / (e.value * f), said, line: e.line });
            }
        }
        None
    }

    /// A stated duration, seconds (`duration_sec`, `Duration: 5 s`, `duration_ms`), with the
    /// setting as written.
    pub(crate) fn duration_s(&self) -> Option<(f64, String)> {
        self.entries.iter().find_map(|e| {
            let mut toks = tokens(&e.key);
            toks.extend(tokens(&e.unit));
            if !toks.iter().any(|t| t == "duration") || !(e.value > 0.0 && e.value.is_finite()) {
                return None;
            }
            let f = if toks.iter().any(|t| t == "ms") {
                1e-3
            } else if toks.iter().any(|t| t == "min") {
                60.0
            } else {
                1.0
            };
            let said = if e.unit.is_empty() { format!("{} = {}", e.key, e.value) } else { format!("{} = {} {}", e.key, e.value, e.unit) };
            Some((e.value * f, said))
        })
    }

    /// "trigger_start_deg = 45, sample_rate = 1000, duration_sec = 5 (lines 1–2)".
    pub(crate) fn describe(&self) -> String {
        let list: Vec<String> = self
            .entries
            .iter()
            .take(8)
            .map(|e| if e.unit.is_empty() { format!("{} = {}", e.key, e.value) } else { format!("{} = {} {}", e.key, e.value, e.unit) })
            .collect();
        let more = if self.entries.len() > 8 { format!(" and {} more", self.entries.len() - 8) } else { String::new() };
        let (lo, hi) = (self.lines.iter().min().copied().unwrap_or(0), self.lines.iter().max().copied().unwrap_or(0));
        let where_ = if lo == hi { format!("line {lo}") } else { format!("lines {lo}–{hi}") };
        format!("{}{more} ({where_})", list.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_over_values() {
        let m = Meta::parse(&[(1, "trigger_start_deg, sample_rate, duration_sec"), (2, "45, 1000, 5 ")]);
        assert_eq!(m.entries.len(), 3);
        assert_eq!(m.lines, [1, 2]);
        let r = m.sample_rate().unwrap();
        assert_eq!((r.hz, r.said.as_str(), r.line), (1000.0, "sample_rate = 1000", 2));
        assert_eq!(m.duration_s(), Some((5.0, "duration_sec = 5".to_string())));
        assert_eq!(m.describe(), "trigger_start_deg = 45, sample_rate = 1000, duration_sec = 5 (lines 1–2)");
        assert!(is_values_line("trigger_start_deg, sample_rate, duration_sec", "45, 1000, 5 ", &[1, 1, 1]));
        assert!(!is_values_line("t, phi", "0, 1", &[2, 2]));
        assert!(!is_values_line("t, phi, x", "0, 1, 2", &[2, 3]));
    }

    #[test]
    fn key_value_lines() {
        let m = Meta::parse(&[(1, "# Sample rate: 250 Hz"), (2, "dt = 4 ms"), (3, "Run.cmbl 3/4/2021 10:15:02 ."), (4, "#multi:")]);
        assert_eq!(m.entries.len(), 2, "{m:?}");
        assert_eq!(m.sample_rate().map(|r| r.hz), Some(250.0));
        let m = Meta::parse(&[(1, "interval (ms): 10")]);
        assert!((m.sample_rate().unwrap().hz - 100.0).abs() < 1e-9);
        let m = Meta::parse(&[(1, "Sampling frequency = 2 kHz")]);
        assert_eq!(m.sample_rate().map(|r| r.hz), Some(2000.0));
        assert_eq!(Meta::parse(&[(1, "rate: -5")]).sample_rate(), None);
    }
}
