//! Dialect sniffing: where the data starts, the delimiter, the decimal mark.
//!
//! Hand-written because the `csv` crate splits but does not sniff. Everything here looks at a
//! bounded sample (the lines above the data and the first [`SAMPLE_LINES`] data lines), so the cost
//! does not grow with the file beyond one scan for the first data line.

use std::borrow::Cow;

/// Data lines looked at to choose the delimiter and decimal mark.
pub(crate) const SAMPLE_LINES: usize = 200;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Delim {
    Tab,
    Semicolon,
    Comma,
    /// Runs of spaces and tabs (Tracker's space option, aligned text tables).
    Whitespace,
}

impl Delim {
    pub(crate) fn byte(self) -> u8 {
        match self {
            Delim::Tab => b'\t',
            Delim::Semicolon => b';',
            Delim::Comma => b',',
            Delim::Whitespace => b' ',
        }
    }
    pub(crate) fn describe(self) -> &'static str {
        match self {
            Delim::Tab => "tab-delimited",
            Delim::Semicolon => "semicolon-delimited",
            Delim::Comma => "comma-delimited",
            Delim::Whitespace => "whitespace-delimited",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum LineKind {
    Blank,
    Numeric,
    Text,
}

/// A value cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Cell {
    Value(f64),
    /// Empty, `NaN`, `N/A`, `-` and the like.
    Missing(&'static str),
    Infinite,
    Bad,
}

/// Strips what wraps a number in the exports seen: spaces, quotes, an Excel `'` text marker,
/// and maps the Unicode minus sign to `-`.
fn clean(s: &str) -> Cow<'_, str> {
    let t = s.trim().trim_matches('"').trim();
    let t = t.strip_prefix('\'').unwrap_or(t).trim();
    if t.contains('\u{2212}') { Cow::Owned(t.replace('\u{2212}', "-")) } else { Cow::Borrowed(t) }
}

/// Reads one cell. `decimal_comma` turns every `,` into `.` first.
pub(crate) fn parse_cell(s: &str, decimal_comma: bool) -> Cell {
    let t = clean(s);
    if t.is_empty() {
        return Cell::Missing("empty cell");
    }
    let lower = t.to_ascii_lowercase();
    match lower.as_str() {
        "nan" | "-nan" | "+nan" => return Cell::Missing("NaN"),
        "na" | "n/a" | "#n/a" | "null" | "none" | "-" | "--" | "?" => return Cell::Missing("missing value"),
        _ => {}
    }
    let parsed = if decimal_comma && t.contains(',') { t.replace(',', ".").parse::<f64>() } else { t.parse::<f64>() };
    match parsed {
        Ok(v) if v.is_finite() => Cell::Value(v),
        Ok(v) if v.is_nan() => Cell::Missing("NaN"),
        Ok(_) => Cell::Infinite,
        Err(_) => Cell::Bad,
    }
}

fn is_number_token(s: &str) -> bool {
    !matches!(parse_cell(s, false), Cell::Bad)
}

/// Numeric when at least half of the tokens (split at any candidate delimiter) read as numbers;
/// so `0.5,abc` is a (bad) data row, while `Time (s),Angle (rad)` and `Run 1: Time (s)` are text.
pub(crate) fn classify_line(line: &str) -> LineKind {
    let (mut total, mut numeric) = (0usize, 0usize);
    for tok in line.split([',', ';', '\t', ' ']) {
        let c = clean(tok);
        if c.is_empty() {
            continue;
        }
        total += 1;
        if is_number_token(&c) {
            numeric += 1;
        }
    }
    if total == 0 {
        LineKind::Blank
    } else if numeric * 2 >= total {
        LineKind::Numeric
    } else {
        LineKind::Text
    }
}

/// Field count outside double quotes, trailing empty fields not counted.
pub(crate) fn count_fields(line: &str, d: Delim) -> usize {
    if d == Delim::Whitespace {
        return line.split_whitespace().count();
    }
    let delim = char::from(d.byte());
    let (mut fields, mut last_nonempty, mut in_quotes, mut nonempty) = (1usize, 0usize, false, false);
    for c in line.chars() {
        if c == '"' {
            in_quotes = !in_quotes;
            nonempty = true;
        } else if c == delim && !in_quotes {
            if nonempty {
                last_nonempty = fields;
            }
            fields += 1;
            nonempty = false;
        } else if !c.is_whitespace() {
            nonempty = true;
        }
    }
    if nonempty {
        last_nonempty = fields;
    }
    last_nonempty
}

/// Splits one line with the `csv` crate (quotes honoured), trimmed, trailing empty fields dropped.
pub(crate) fn split_line(line: &str, d: Delim) -> Vec<String> {
    let owned;
    let line = if d == Delim::Whitespace && line.contains('\t') {
        owned = line.replace('\t', " ");
        owned.as_str()
    } else {
        line
    };
    let mut rdr = reader(line.as_bytes(), d);
    let mut rec = csv::StringRecord::new();
    let mut out: Vec<String> = match rdr.read_record(&mut rec) {
        Ok(true) => rec.iter().map(|f| f.trim().to_owned()).collect(),
        _ => Vec::new(),
    };
    if d == Delim::Whitespace {
        out.retain(|f| !f.is_empty());
    }
    while out.last().is_some_and(|f| f.is_empty()) {
        out.pop();
    }
    out
}

/// The one reader configuration used for header lines and the data body.
pub(crate) fn reader(bytes: &[u8], d: Delim) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new().has_headers(false).flexible(true).delimiter(d.byte()).buffer_capacity(16 * 1024).from_reader(bytes)
}

/// Modal value and how many share it.
fn mode(counts: &[usize]) -> (usize, usize) {
    let keys: Vec<f64> = counts.iter().map(|&c| c as f64).collect();
    let sorted: Vec<usize> = crate::order::order_by(&keys).into_iter().map(|i| counts[i]).collect();
    let (mut best, mut best_n, mut i) = (0usize, 0usize, 0usize);
    while let Some(&v) = sorted.get(i) {
        let n = sorted.get(i..).map_or(0, |s| s.iter().take_while(|&&x| x == v).count());
        if n > best_n || (n == best_n && v > best) {
            best = v;
            best_n = n;
        }
        i += n.max(1);
    }
    (best, best_n)
}

/// The delimiter: the first of tab, semicolon, comma, whitespace that splits the sample data lines
/// into a consistent count of at least two fields *and* whose count matches the header line; else
/// the first consistent one; else comma (one column). Tab and semicolon go first because a decimal
/// comma makes comma look consistent in tab/semicolon files; the header check stops comma winning
/// over whitespace in `0,032 30,47 23,79` (decimal commas, space-delimited) under `t x y`.
/// Returns the delimiter and the modal data field count.
pub(crate) fn choose_delimiter(sample: &[&str], header: Option<&str>) -> (Delim, usize) {
    let mut consistent: Option<(Delim, usize)> = None;
    for d in [Delim::Tab, Delim::Semicolon, Delim::Comma, Delim::Whitespace] {
        let counts: Vec<usize> = sample.iter().map(|l| count_fields(l, d)).collect();
        let (m, n) = mode(&counts);
        if m < 2 || n * 10 < counts.len() * 6 {
            continue;
        }
        let h = header.map_or(0, |h| count_fields(h, d));
        if header.is_none() || h == m || (d == Delim::Comma && h * 2 == m) {
            return (d, m);
        }
        if consistent.is_none() {
            consistent = Some((d, m));
        }
    }
    if consistent.is_some() {
        return consistent.unwrap_or((Delim::Comma, 1));
    }
    // Ragged files: no consistent count, but a header of several names and mostly several fields.
    if let Some(h) = header {
        for d in [Delim::Tab, Delim::Semicolon, Delim::Comma, Delim::Whitespace] {
            let hc = count_fields(h, d);
            let multi = sample.iter().filter(|l| count_fields(l, d) >= 2).count();
            if hc >= 2 && multi * 10 >= sample.len() * 6 {
                let m = sample.iter().map(|l| count_fields(l, d)).max().unwrap_or(1);
                return (d, m.min(hc.max(2)));
            }
        }
    }
    (Delim::Comma, 1)
}

fn is_int(s: &str) -> bool {
    let d = s.strip_prefix(['-', '+', '\u{2212}']).unwrap_or(s);
    !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit())
}

/// The part after a decimal comma: digits, then maybe an exponent (`751839330E-1`).
fn is_fraction(s: &str) -> bool {
    let (mant, exp) = match s.find(['e', 'E']) {
        Some(i) => (s.get(..i).unwrap_or(""), s.get(i + 1..)),
        None => (s, None),
    };
    !mant.is_empty() && mant.bytes().all(|b| b.is_ascii_digit()) && exp.is_none_or(is_int)
}

/// Whether a comma-split row is pairs `int,fraction` making `names` values.
pub(crate) fn row_pairs_ok(fields: &[&str], names: usize) -> bool {
    fields.len() == 2 * names
        && fields.chunks(2).all(|p| match p {
            [a, b] => is_int(a.trim()) && is_fraction(b.trim()),
            _ => false,
        })
}

/// Decimal comma when cells with a comma read as numbers (comma → point) at least as often as
/// cells with a point, and at least one does. Returns (decimal_comma, mixed).
pub(crate) fn decimal_comma(rows: &[Vec<String>]) -> (bool, bool) {
    let (mut comma, mut point) = (0usize, 0usize);
    for f in rows.iter().flatten() {
        if f.contains(',') && !f.contains('.') && matches!(parse_cell(f, true), Cell::Value(_)) {
            comma += 1;
        } else if f.contains('.') && matches!(parse_cell(f, false), Cell::Value(_)) {
            point += 1;
        }
    }
    (comma > 0 && comma >= point, comma > 0 && point > 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells() {
        assert_eq!(parse_cell("1.751839330E-1", false), Cell::Value(0.1751839330));
        assert_eq!(parse_cell("1,751839330E-1", true), Cell::Value(0.1751839330));
        assert_eq!(parse_cell("\u{2212}2.5", false), Cell::Value(-2.5));
        assert_eq!(parse_cell("'3", false), Cell::Value(3.0));
        assert_eq!(parse_cell(" NaN ", false), Cell::Missing("NaN"));
        assert_eq!(parse_cell("", false), Cell::Missing("empty cell"));
        assert_eq!(parse_cell("-inf", false), Cell::Infinite);
        assert_eq!(parse_cell("abc", false), Cell::Bad);
        assert_eq!(parse_cell("1,5", false), Cell::Bad);
    }

    #[test]
    fn lines() {
        assert_eq!(classify_line("\"Time (s)\",\"Angle (rad)\""), LineKind::Text);
        assert_eq!(classify_line("Run 1: Time (s),Run 1: Angle (°)"), LineKind::Text);
        assert_eq!(classify_line("0.5,abc"), LineKind::Numeric);
        assert_eq!(classify_line("1,75E-1;NaN"), LineKind::Numeric);
        assert_eq!(classify_line(" ,, "), LineKind::Blank);
        assert_eq!(classify_line("#multi:"), LineKind::Text);
    }

    #[test]
    fn delimiters() {
        assert_eq!(count_fields("t\tx\ty\t", Delim::Tab), 3);
        assert_eq!(count_fields("\"a,b\",c", Delim::Comma), 2);
        let s = ["0,032 30,47 23,79", "0,065 30,50 23,70"];
        assert_eq!(choose_delimiter(&s, Some("t x y")), (Delim::Whitespace, 3));
        let s = ["1,5\t2,5", "2,5\t3,5"];
        assert_eq!(choose_delimiter(&s, Some("\"Time (s)\"\t\"Angle (rad)\"")), (Delim::Tab, 2));
        let s = ["0,799,1,897,2,108"];
        assert_eq!(choose_delimiter(&s, Some("t,x,y,")), (Delim::Comma, 6));
        assert!(row_pairs_ok(&["0", "799", "-1", "897E-1", "2", "108"], 3));
        assert!(!row_pairs_ok(&["0", "799", "1.5", "897"], 2));
        assert_eq!(choose_delimiter(&["1", "2"], Some("angle")), (Delim::Comma, 1));
        let s = ["0;1;a", "0.1;2", "0.2", "0.3;;x", "0.4;5;x;y;z"];
        assert_eq!(choose_delimiter(&s, Some("t;phi;note")), (Delim::Semicolon, 3));
    }
}
