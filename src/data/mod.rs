//! Importing measured records: one time column and one angle (or an (x, y) track) from the CSV
//! and text exports of phyphox, Tracker, Vernier Logger Pro / Graphical Analysis, PASCO Capstone
//! and hand-made files, without a settings dialog, saying exactly what was done.
//!
//! ```
//! use pendulum::data::{import_csv, ImportOptions};
//! let m = import_csv(b"t_s,phi_deg\n0,10\n0.01,9.5\n", &ImportOptions::default()).unwrap();
//! assert_eq!(m.t_s, [0.0, 0.01]);
//! assert!((m.phi_rad[0] - 10f64.to_radians()).abs() < 1e-15);
//! assert_eq!(m.report.summary(), "2 rows, time from 't_s', angle from 'phi_deg' in degrees, no rows skipped");
//! ```
//!
//! # What is sniffed (in this order)
//! 1. **Size**: input over [`ImportOptions::max_bytes`] (default 64 MiB) is refused unread.
//! 2. **Encoding**: UTF-8 (with or without BOM), UTF-16 LE/BE with BOM (or without, recognised by its
//!    zero bytes), else Windows-1252 (old Windows exports with a `°` byte). Zero bytes or other
//!    control characters mean a binary file ([`ImportError::NotText`]).
//! 3. **Line ends**: CRLF, CR and LF are all line ends; line numbers in messages are physical lines.
//! 4. **Where the data starts**: the first line whose tokens are at least half numbers (`NaN`, `inf`
//!    count) and which is followed by another such line (or ends the file). Everything above is
//!    header: Tracker's `#multi:` and track-name lines, Logger Pro's title lines, phyphox's quoted
//!    names. Below it every non-blank line is a row.
//! 5. **Delimiter** (hand-written: the `csv` crate splits but does not sniff): over the first 200 data
//!    lines, the first of tab, semicolon, comma, whitespace runs that gives a consistent field count
//!    of at least two which also matches the column-name line; else the first consistent one. Quotes
//!    are honoured; trailing delimiters (Tracker 6) and trailing empty cells are ignored.
//! 6. **Column names**: the last header line. If it is a units line (every cell a unit: `s`, `°`,
//!    `rad/s`, …) as in Logger Pro (names / short names / units), names come from the lines above it
//!    and units from it. An Excel text-marker `'` before a name is dropped; names are otherwise
//!    returned exactly as read in [`ImportReport::columns`] (never interpreted: show them as text).
//! 7. **Decimal mark**: decimal comma when cells with a comma read as numbers at least as often as
//!    cells with a point. With a comma delimiter a decimal comma splits every value in two
//!    (`0,799,1,897,2,108` under `t,x,y` is three values); this is accepted only when it is
//!    unambiguous: data rows have exactly twice as many fields as there are names and every pair is
//!    `integer,digits` (rows that are not are skipped and counted). When rows have more fields than
//!    names and mostly integers otherwise, the file is refused as ambiguous
//!    ([`ImportError::AmbiguousDecimalComma`]).
//!
//! # Rules for columns
//! - **Units** come from `(…)` or `[…]` (`Time (s)`, `Angle [deg]`, `Angle (°)`,
//!   `"Angle (rad) Run #1"`, `Run 1: Angle (°)`), a units line, or a name suffix (`t_s`, `t_ms`,
//!   `time_us`, `phi_deg`, `angle_rad`, `t_s_nominal`). Time units: s, ms, µs/us, ns, min. The unit
//!   decides before the name does, because phyphox translates names.
//! - **Time**: [`ImportOptions::time_column`], else the first column with a time unit or named
//!   t/time (and a few translations); a time without unit is taken as seconds, with a note. If none is
//!   marked but the first column increases, it is used and a note says so. Otherwise
//!   [`ImportError::NoTimeColumn`]: no sampling rate is ever invented.
//! - **Time order**: times must increase strictly. A row whose time is not after the last accepted
//!   one (duplicate, or backwards) is skipped and counted; more than max(2, 1 %) such rows means the
//!   file is not one run ([`ImportError::TimeNotIncreasing`]). Absolute time (a record starting at
//!   33.692 s) is kept as recorded, and a note gives the start.
//! - **Angle**: [`ImportOptions::angle_column`], else, ranked, columns named θ/φ/phi/theta/angle/tilt
//!   (or translations) with an angle unit, named without unit, with only an angle unit (rad, deg, °),
//!   then encoder counts; the first is taken and, if there were several, all are listed in
//!   [`ImportReport::candidates`]. Never an angular velocity or acceleration (ω, α, rad/s, °/s,
//!   "velocity"), nor a fit residual / uncertainty (`fit_residual_rad`).
//! - **Angle unit**: [`ImportOptions::angle_unit`], else the header's; a Greek θ/φ without unit is
//!   degrees (Tracker); any other angle without unit is degrees if some |value| exceeds 3.3 (beyond
//!   π, impossible in radians for a swinging pendulum) and radians otherwise; a note says which.
//! - **Encoder counts** (`counts`, `pulses`, `ticks` in the name or unit): refused with
//!   [`ImportError::CountsNeedUnit`] unless `angle_unit` is given, in which case the values are read
//!   in that unit (convert counts to degrees first: counts × 360 / counts per revolution).
//! - **(x, y) track**: with [`ImportOptions::pivot_xy`] = (px, py) and columns named `x` and `y` (the
//!   first such pair; Tracker), φ = atan2(x − px, −(y − py)): zero hanging straight down, positive
//!   toward +x, with the y axis pointing up (Tracker's default). Without a pivot:
//!   [`ImportError::PivotNeeded`].
//! - **Angular velocity only** (phyphox gyroscope files): [`ImportError::AngularVelocityOnly`]; it is
//!   not integrated (the start angle is unknown and the integral drifts).
//! - **Bad cells**: an empty, `NaN`, `N/A` or infinite cell in the time or angle column skips the row
//!   (counted, the first 20 listed with line numbers); so does a row too short to hold them, and a
//!   row that is all text. A cell that cannot be read as a number in a numeric row is an error
//!   ([`ImportError::NotANumber`]) naming the line and column. Other columns are never read.
//! - At least two rows must remain ([`ImportError::TooFewRows`]).
//!
//! Nothing here panics on any input, and the work is linear in the input size.
//!
//! # Summary examples
//! - `2,330 rows, time from 't_s', angle from 'angle_rad' in radians, no rows skipped`
//! - `1,204 rows, time from 'Time (s)', angle from 'θ' in degrees, 3 rows skipped (3 NaN)`
//! - `6 rows, time from 't_ms' in ms, angle from 'angle_rad' in radians, 1 row skipped (1 duplicate time)`
//! - `5 rows, time from 't', angle from track (x, y) about pivot (0, 0.5) in radians, no rows skipped`

mod columns;
mod decode;
mod sniff;

use std::borrow::Cow;
use std::fmt;

use serde::{Deserialize, Serialize};

use columns::{Column, Kind};
use sniff::{Cell, Delim, LineKind};

/// How many skipped rows are listed individually in [`ImportReport::skipped`].
pub const MAX_SKIPPED_LISTED: usize = 20;

/// Choices the user can make; everything defaults to automatic.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ImportOptions {
    /// 0-based column index of the time; `None` = automatic.
    pub time_column: Option<usize>,
    /// 0-based column index of the angle; `None` = automatic.
    pub angle_column: Option<usize>,
    /// Unit of the angle column, overriding the header; `None` = from the header (see module doc).
    pub angle_unit: Option<AngleUnit>,
    /// Pivot position of an (x, y) track, in the track's units. φ = atan2(x − px, −(y − py)),
    /// zero straight down, positive toward +x, y axis up.
    pub pivot_xy: Option<(f64, f64)>,
    /// Larger input is refused with [`ImportError::TooLarge`]. Default 64 MiB.
    pub max_bytes: usize,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions { time_column: None, angle_column: None, angle_unit: None, pivot_xy: None, max_bytes: 64 * 1024 * 1024 }
    }
}

/// Unit of an angle column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum AngleUnit {
    #[default]
    Rad,
    Deg,
}

impl AngleUnit {
    /// "radians" or "degrees".
    pub fn name(self) -> &'static str {
        match self {
            AngleUnit::Rad => "radians",
            AngleUnit::Deg => "degrees",
        }
    }
    fn to_rad(self, v: f64) -> f64 {
        match self {
            AngleUnit::Rad => v,
            AngleUnit::Deg => v.to_radians(),
        }
    }
}

/// An imported record.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Measurement {
    /// Time in seconds, strictly increasing, as recorded (not shifted to start at zero).
    pub t_s: Vec<f64>,
    /// Angle from the downward vertical, radians.
    pub phi_rad: Vec<f64>,
    pub report: ImportReport,
}

/// What the importer did. All strings taken from the file (`columns`, column names, reasons) are
/// plain text as read: display them as text, never as markup.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ImportReport {
    /// Data rows met (non-blank lines below the header), imported or not.
    pub rows_read: usize,
    /// Rows not imported; `rows_read - rows_skipped == t_s.len()`.
    pub rows_skipped: usize,
    /// The first [`MAX_SKIPPED_LISTED`] skipped rows: (1-based line, reason).
    pub skipped: Vec<(usize, String)>,
    /// Skipped rows by kind ("NaN", "duplicate time", …) with counts, in order of first occurrence.
    pub skip_kinds: Vec<(String, usize)>,
    /// e.g. "semicolon-delimited, decimal comma, UTF-8 with BOM, CRLF line ends, 1 header line".
    pub dialect: String,
    /// Column names as read ("column 3" where the file has none).
    pub columns: Vec<String>,
    /// Unit of each column as found in the header ("" where none).
    pub column_units: Vec<String>,
    pub time_column: String,
    /// The angle column's name; for an (x, y) track "x, y" (the two names).
    pub angle_column: String,
    /// The unit the angle column was read in (radians for a track).
    pub angle_unit: AngleUnit,
    /// "s", "ms", "µs", "ns" or "min".
    pub time_unit: String,
    /// Angle-column candidates, best first, when there was more than one (the first was taken).
    pub candidates: Vec<usize>,
    /// The pivot used when the angle came from an (x, y) track.
    pub pivot: Option<(f64, f64)>,
    /// Everything decided that the user may want to check.
    pub notes: Vec<String>,
}

fn thousands(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::with_capacity(s.len() + s.len() / 3);
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A number for messages: rounded to 1e-9 (float noise off), shortest form.
fn num(x: f64) -> String {
    let r = (x * 1e9).round() / 1e9;
    if r.is_finite() && x.abs() < 1e9 { format!("{r}") } else { format!("{x}") }
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{} {}", thousands(n), if n == 1 { one } else { many })
}

impl ImportReport {
    /// One line for people, e.g.
    /// `1,204 rows, time from 'Time (s)', angle from 'θ' in degrees, 3 rows skipped (3 NaN)`.
    /// The row count is [`rows_read`](Self::rows_read), skipped ones included.
    pub fn summary(&self) -> String {
        let mut s = format!("{}, time from '{}'", plural(self.rows_read, "row", "rows"), self.time_column);
        if self.time_unit != "s" {
            s.push_str(&format!(" in {}", self.time_unit));
        }
        match self.pivot {
            Some((px, py)) => s.push_str(&format!(", angle from track ({}) about pivot ({}, {}) in radians", self.angle_column, num(px), num(py))),
            None => s.push_str(&format!(", angle from '{}' in {}", self.angle_column, self.angle_unit.name())),
        }
        if self.rows_skipped == 0 {
            s.push_str(", no rows skipped");
        } else {
            let kinds: Vec<String> = self.skip_kinds.iter().map(|(k, n)| format!("{n} {k}")).collect();
            s.push_str(&format!(", {} skipped ({})", plural(self.rows_skipped, "row", "rows"), kinds.join(", ")));
        }
        s
    }
}

/// Why a file could not be imported. Every message says what and where (1-based line, column name).
#[derive(Clone, Debug, PartialEq)]
pub enum ImportError {
    TooLarge { bytes: usize, max: usize },
    NotText { line: usize, detail: String },
    Empty,
    NoData { header_lines: usize, last_line: usize },
    TooFewRows { rows: usize, rows_read: usize, line: usize, first_skip: Option<(usize, String)> },
    ColumnOutOfRange { option: &'static str, index: usize, columns: usize },
    SameColumn { index: usize, name: String },
    NoTimeColumn { columns: Vec<String> },
    NoAngleColumn { columns: Vec<String> },
    AngularVelocityOnly { columns: Vec<String> },
    PivotNeeded { x: String, y: String },
    CountsNeedUnit { column: String },
    AmbiguousDecimalComma { line: usize, fields: usize, names: usize },
    NotANumber { line: usize, column: String, text: String },
    TimeNotIncreasing { line: usize, column: String, t: f64, prev_line: usize, prev_t: f64, out_of_order: usize },
}

fn quoted_list(names: &[String]) -> String {
    let shown: Vec<String> = names.iter().take(12).map(|n| format!("'{n}'")).collect();
    let more = if names.len() > 12 { format!(" and {} more", names.len() - 12) } else { String::new() };
    format!("{}{more}", shown.join(", "))
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ImportError::*;
        match self {
            TooLarge { bytes, max } => {
                write!(f, "the file is {} bytes, over the limit of {} bytes (max_bytes); split it or raise the limit", thousands(*bytes), thousands(*max))
            }
            NotText { line, detail } => write!(f, "line {line}: not a text file ({detail}); export the data as CSV or tab-separated text"),
            Empty => write!(f, "the file is empty: no lines with data"),
            NoData { header_lines, last_line } => write!(
                f,
                "no data rows: the file has only {} (up to line {last_line}) and no numeric rows below",
                plural(*header_lines, "header line", "header lines")
            ),
            TooFewRows { rows, rows_read, line, first_skip } => {
                write!(
                    f,
                    "line {line}: the data start here, but only {} of {} read can be used; at least 2 are needed",
                    plural(*rows, "row", "rows"),
                    rows_read
                )?;
                if let Some((line, why)) = first_skip {
                    write!(f, " (first skipped: line {line}: {why})")?;
                }
                Ok(())
            }
            ColumnOutOfRange { option, index, columns } => write!(
                f,
                "{option} = {index} is out of range: the file has {} (indices 0 to {})",
                plural(*columns, "column", "columns"),
                columns.saturating_sub(1)
            ),
            SameColumn { index, name } => write!(f, "column {index} ('{name}') cannot be both the time and the angle"),
            NoTimeColumn { columns } => write!(
                f,
                "no time column: none of {} is named or unit-marked as time, and the first column does not increase; choose one with time_column (no sampling rate is assumed)",
                quoted_list(columns)
            ),
            NoAngleColumn { columns } => write!(
                f,
                "no angle column: none of {} is named as an angle (θ, φ, angle) or has an angle unit (rad, deg, °); choose one with angle_column",
                quoted_list(columns)
            ),
            AngularVelocityOnly { columns } => write!(
                f,
                "the file holds angular velocity, not angle ({}); it is not integrated here: export an angle (e.g. video tracking), or integrate it yourself",
                quoted_list(columns)
            ),
            PivotNeeded { x, y } => write!(
                f,
                "columns '{x}' and '{y}' are a position track, not an angle: give the pivot position (pivot_xy, in the track's units) to turn it into an angle"
            ),
            CountsNeedUnit { column } => write!(
                f,
                "column '{column}' holds encoder counts or pulses, not an angle: convert to degrees (counts × 360 / counts per revolution), or set angle_unit if the values already are degrees or radians"
            ),
            AmbiguousDecimalComma { line, fields, names } => write!(
                f,
                "line {line}: comma as delimiter and as decimal mark is ambiguous here: up to {fields} fields under {names} column names, not exactly twice as many; re-export with tab or semicolon as delimiter"
            ),
            NotANumber { line, column, text } => write!(f, "line {line}: column '{column}': cannot read '{text}' as a number"),
            TimeNotIncreasing { line, column, t, prev_line, prev_t, out_of_order } => write!(
                f,
                "line {line}: column '{column}': time {} s does not come after {} s (line {prev_line}); {} out of order, too many to skip: is this more than one run in one file? Split it or choose another time_column",
                num(*t),
                num(*prev_t),
                plural(*out_of_order, "row", "rows")
            ),
        }
    }
}

impl std::error::Error for ImportError {}

/// Shortens text from the file for a message.
fn excerpt(s: &str, max_chars: usize) -> String {
    let t = s.trim();
    if t.chars().count() <= max_chars { t.to_owned() } else { format!("{}…", t.chars().take(max_chars).collect::<String>()) }
}

/// Where the header ends and the data begins.
struct Layout<'a> {
    /// Non-blank lines above the data: (line number, text).
    preamble: Vec<(usize, &'a str)>,
    data_line: usize,
    data_offset: usize,
    /// The first numeric data lines, for sniffing.
    sample: Vec<&'a str>,
}

fn locate(text: &str) -> Result<Layout<'_>, ImportError> {
    let mut preamble = Vec::new();
    let mut pending: Option<(usize, usize, &str)> = None;
    let mut found = None;
    let mut offset = 0usize;
    for (i, line) in text.split('\n').enumerate() {
        match sniff::classify_line(line) {
            LineKind::Blank => {}
            LineKind::Numeric => {
                if let Some(p) = pending {
                    found = Some(p);
                    break;
                }
                pending = Some((i + 1, offset, line));
            }
            LineKind::Text => {
                // A lone numeric line between text lines is header (e.g. "90, 1000, 5" settings).
                if let Some((ln, _, l)) = pending.take() {
                    preamble.push((ln, l));
                }
                preamble.push((i + 1, line));
            }
        }
        offset += line.len() + 1;
    }
    let Some((data_line, data_offset, _)) = found.or(pending) else {
        return Err(match preamble.last() {
            None => ImportError::Empty,
            Some(&(last_line, _)) => ImportError::NoData { header_lines: preamble.len(), last_line },
        });
    };
    let sample = text.get(data_offset..).unwrap_or("").split('\n').filter(|l| sniff::classify_line(l) == LineKind::Numeric).take(sniff::SAMPLE_LINES).collect();
    Ok(Layout { preamble, data_line, data_offset, sample })
}

/// The header as understood: names, units line, extra name lines.
struct Header {
    names: Vec<String>,
    units: Option<Vec<String>>,
    short: Option<Vec<String>>,
    /// Header lines used for names/units.
    used: usize,
}

fn read_header(preamble: &[(usize, &str)], delim: Delim) -> Header {
    let mut it = preamble.iter().rev();
    let Some(&(_, last)) = it.next() else {
        return Header { names: Vec::new(), units: None, short: None, used: 0 };
    };
    let last_fields = sniff::split_line(last, delim);
    let full = |f: &Vec<String>| f.len() >= 2 && f.iter().all(|s| !s.is_empty());
    if columns::is_units_line(&last_fields)
        && let Some(&(_, above)) = it.next()
    {
        // Logger Pro: names, short names, units.
        let short = sniff::split_line(above, delim);
        if short.len() >= last_fields.len() && full(&short) {
            if let Some(&(_, top)) = it.next() {
                let long = sniff::split_line(top, delim);
                if long.len() == short.len() && full(&long) {
                    return Header { names: long, units: Some(last_fields), short: Some(short), used: 3 };
                }
            }
            return Header { names: short, units: Some(last_fields), short: None, used: 2 };
        }
    }
    Header { names: last_fields, units: None, short: None, used: 1 }
}

/// Which columns feed the angle.
#[derive(Clone, Copy, Debug)]
enum Source {
    Angle(usize),
    Track { x: usize, y: usize, px: f64, py: f64 },
}

/// One data row's fields, with the decimal-comma pairing undone.
struct Row<'r> {
    fields: &'r [&'r str],
    paired: bool,
}

impl<'r> Row<'r> {
    fn get(&self, j: usize) -> Option<Cow<'r, str>> {
        if self.paired {
            let a = self.fields.get(j.checked_mul(2)?)?;
            let b = self.fields.get(j.checked_mul(2)?.checked_add(1)?)?;
            Some(Cow::Owned(format!("{}.{}", a.trim(), b.trim())))
        } else {
            self.fields.get(j).map(|s| Cow::Borrowed(*s))
        }
    }
    fn width(&self) -> usize {
        if self.paired { self.fields.len() / 2 } else { self.fields.len() }
    }
    fn all_text(&self) -> bool {
        self.fields.iter().all(|f| matches!(sniff::parse_cell(f, true), Cell::Bad | Cell::Missing("empty cell")))
    }
}

/// Skipped-row bookkeeping.
#[derive(Default)]
struct Skips {
    count: usize,
    listed: Vec<(usize, String)>,
    kinds: Vec<(String, usize)>,
}

impl Skips {
    fn add(&mut self, line: usize, kind: &str, reason: String) {
        self.count += 1;
        if self.listed.len() < MAX_SKIPPED_LISTED {
            self.listed.push((line, reason));
        }
        match self.kinds.iter_mut().find(|(k, _)| k == kind) {
            Some((_, n)) => *n += 1,
            None => self.kinds.push((kind.to_owned(), 1)),
        }
    }
}

/// Imports a record. See the module documentation for every rule applied.
pub fn import_csv(bytes: &[u8], opts: &ImportOptions) -> Result<Measurement, ImportError> {
    if bytes.len() > opts.max_bytes {
        return Err(ImportError::TooLarge { bytes: bytes.len(), max: opts.max_bytes });
    }
    let decoded = decode::decode(bytes)?;
    let mut notes = decoded.notes.clone();
    let text = decoded.text.as_str();
    let layout = locate(text)?;
    let (delim, width) = sniff::choose_delimiter(&layout.sample, layout.preamble.last().map(|p| p.1));
    let header = read_header(&layout.preamble, delim);
    let mut names = header.names.clone();
    if names.iter().any(|n| n.starts_with('\'')) {
        notes.push("Excel text marker ' removed from column names".to_owned());
    }
    for n in &mut names {
        if let Some(s) = n.strip_prefix('\'') {
            *n = s.trim().to_owned();
        }
    }

    // Decimal mark, and the comma-delimited decimal-comma case.
    let sample_rows: Vec<Vec<String>> = layout.sample.iter().map(|l| sniff::split_line(l, delim)).collect();
    let h = names.len();
    let mut paired = false;
    let wider = sample_rows.iter().filter(|r| r.len() > h).count();
    if delim == Delim::Comma && h >= 1 && wider > 0 {
        let ok = sample_rows
            .iter()
            .filter(|r| {
                let refs: Vec<&str> = r.iter().map(String::as_str).collect();
                sniff::row_pairs_ok(&refs, h)
            })
            .count();
        if width == 2 * h && ok * 10 >= sample_rows.len() * 9 {
            paired = true;
            notes.push(format!("comma used both as delimiter and decimal mark: {width} fields per row re-joined pairwise into {h} values"));
        } else if wider * 2 >= sample_rows.len() {
            let (ints, total) = sample_rows
                .iter()
                .flatten()
                .filter(|f| !f.is_empty())
                .fold((0usize, 0usize), |(i, t), f| (i + usize::from(f.trim().bytes().all(|b| b.is_ascii_digit() || b == b'-' || b == b'+')), t + 1));
            if ints * 2 > total {
                let fields = sample_rows.iter().map(Vec::len).max().unwrap_or(width);
                return Err(ImportError::AmbiguousDecimalComma { line: layout.data_line, fields, names: h });
            }
        }
    }
    let (dec_comma, mixed) = if paired { (true, false) } else { sniff::decimal_comma(&sample_rows) };
    if mixed {
        notes.push("both decimal commas and decimal points seen; commas read as decimal marks".to_owned());
    }

    // Columns.
    let data_width = if paired { width / 2 } else { width };
    let ncols = names.len().max(data_width).max(1);
    let cols: Vec<Column> = (0..ncols)
        .map(|j| {
            let name = names.get(j).filter(|n| !n.is_empty()).cloned().unwrap_or_else(|| format!("column {}", j + 1));
            let unit = header.units.as_ref().and_then(|u| u.get(j)).map(String::as_str);
            let short: Vec<&str> = header.short.as_ref().and_then(|s| s.get(j)).map(String::as_str).into_iter().collect();
            columns::classify(&name, unit, &short)
        })
        .collect();
    let col_names: Vec<String> = cols.iter().map(|c| c.name.clone()).collect();
    let name_of = |j: usize| cols.get(j).map_or_else(|| format!("column {}", j + 1), |c| c.name.clone());
    for (opt, v) in [("time_column", opts.time_column), ("angle_column", opts.angle_column)] {
        if let Some(index) = v
            && index >= ncols
        {
            return Err(ImportError::ColumnOutOfRange { option: opt, index, columns: ncols });
        }
    }

    // Angle source.
    let first_of = |k: &Kind| cols.iter().position(|c| &c.kind == k);
    let mut candidates = Vec::new();
    let source = if let Some(a) = opts.angle_column {
        if opts.pivot_xy.is_some() {
            notes.push("pivot_xy ignored: angle_column was given".to_owned());
        }
        Source::Angle(a)
    } else if let (Some((px, py)), Some(x), Some(y)) = (opts.pivot_xy, first_of(&Kind::X), first_of(&Kind::Y)) {
        Source::Track { x, y, px, py }
    } else {
        let rank = |c: &Column| match c.kind {
            Kind::Angle { unit: Some(_), named: true } => Some(0),
            Kind::Angle { unit: None, named: true } => Some(1),
            Kind::Angle { .. } => Some(2),
            Kind::Counts => Some(3),
            _ => None,
        };
        let mut ranked: Vec<(u8, usize)> =
            cols.iter().enumerate().filter(|(j, _)| Some(*j) != opts.time_column).filter_map(|(j, c)| rank(c).map(|r| (r, j))).collect();
        ranked.sort_unstable();
        candidates = ranked.iter().map(|&(_, j)| j).collect();
        if let Some(&a) = candidates.first() {
            Source::Angle(a)
        } else if let (Some(x), Some(y)) = (first_of(&Kind::X), first_of(&Kind::Y)) {
            return Err(ImportError::PivotNeeded { x: name_of(x), y: name_of(y) });
        } else if cols.iter().any(|c| c.kind == Kind::AngularRate) {
            let rates = cols.iter().filter(|c| c.kind == Kind::AngularRate).map(|c| c.name.clone()).collect();
            return Err(ImportError::AngularVelocityOnly { columns: rates });
        } else if names.is_empty() && ncols == 2 && opts.time_column.is_none_or(|t| t == 0) {
            notes.push("no column names; column 2 taken as the angle".to_owned());
            Source::Angle(1)
        } else {
            return Err(ImportError::NoAngleColumn { columns: col_names });
        }
    };
    if opts.pivot_xy.is_some() && matches!(source, Source::Angle(_)) && opts.angle_column.is_none() {
        notes.push("pivot_xy ignored: no columns named x and y".to_owned());
    }
    if candidates.len() < 2 {
        candidates.clear();
    }

    // Time column.
    let angle_cols: Vec<usize> = match source {
        Source::Angle(a) => vec![a],
        Source::Track { x, y, .. } => vec![x, y],
    };
    let time = match opts.time_column {
        Some(t) => t,
        None => match cols.iter().position(|c| matches!(c.kind, Kind::Time(_))) {
            Some(t) if !angle_cols.contains(&t) => t,
            _ => {
                let increasing = {
                    let mut last = f64::NEG_INFINITY;
                    let mut n = 0usize;
                    let mut ok = true;
                    for r in &sample_rows {
                        let refs: Vec<&str> = r.iter().map(String::as_str).collect();
                        let row = Row { fields: &refs, paired };
                        if let Some(Cell::Value(v)) = row.get(0).map(|s| sniff::parse_cell(&s, dec_comma)) {
                            ok &= v > last;
                            last = v;
                            n += 1;
                        }
                    }
                    ok && n >= 2
                };
                if increasing && !angle_cols.contains(&0) {
                    notes.push(format!("no column is marked as time; using the first column '{}' because it increases", name_of(0)));
                    0
                } else {
                    return Err(ImportError::NoTimeColumn { columns: col_names });
                }
            }
        },
    };
    if angle_cols.contains(&time) {
        return Err(ImportError::SameColumn { index: time, name: name_of(time) });
    }
    let time_col = cols.get(time);
    let (t_scale, t_unit) = match time_col.map(|c| &c.kind) {
        Some(Kind::Time(Some((f, u)))) => (*f, *u),
        _ => {
            notes.push(format!("no time unit for '{}'; seconds assumed", name_of(time)));
            (1.0, "s")
        }
    };
    let time_name = name_of(time);

    // Angle unit (before reading, except for the value-range rule).
    let mut unit_from_values = false;
    let angle_unit = match source {
        Source::Track { .. } => AngleUnit::Rad,
        Source::Angle(a) => {
            let c = cols.get(a);
            let header_unit = match c.map(|c| &c.kind) {
                Some(Kind::Angle { unit: Some(u), .. }) => Some(*u),
                _ => None,
            };
            let is_counts = c.is_some_and(|c| c.kind == Kind::Counts);
            if is_counts && opts.angle_unit.is_none() {
                return Err(ImportError::CountsNeedUnit { column: name_of(a) });
            }
            match (opts.angle_unit, header_unit) {
                (Some(u), h) => {
                    if is_counts {
                        notes.push(format!("column '{}' holds encoder counts; read as {} as requested", name_of(a), u.name()));
                    } else if h.is_some_and(|h| h != u) {
                        notes.push(format!("angle unit set to {} by the caller; the header says {}", u.name(), h.map_or("", AngleUnit::name)));
                    }
                    u
                }
                (None, Some(u)) => u,
                (None, None) if c.is_some_and(|c| c.greek_no_unit) => {
                    notes.push(format!("'{}' has no unit; read as degrees (Tracker's default); set angle_unit to override", name_of(a)));
                    AngleUnit::Deg
                }
                (None, None) => {
                    unit_from_values = true;
                    AngleUnit::Rad
                }
            }
        }
    };
    if let Source::Angle(a) = source
        && cols.get(a).is_some_and(|c| matches!(c.kind, Kind::AngularRate | Kind::Derived))
    {
        notes.push(format!("column '{}' does not look like a measured angle, but was chosen", name_of(a)));
    }

    // Read all rows.
    let body_str = text.get(layout.data_offset..).unwrap_or("");
    let body: Cow<'_, str> =
        if delim == Delim::Whitespace && body_str.contains('\t') { Cow::Owned(body_str.replace('\t', " ")) } else { Cow::Borrowed(body_str) };
    let body_bytes = body.as_bytes();
    let mut rdr = sniff::reader(body_bytes, delim);
    let mut rec = csv::StringRecord::new();
    let mut skips = Skips::default();
    let mut rows_read = 0usize;
    let (mut t_s, mut raw) = (Vec::new(), Vec::new());
    let mut last: Option<(f64, usize)> = None;
    let mut first_disorder: Option<(usize, f64, usize, f64)> = None;
    let mut disorder = 0usize;
    let mut above_pivot = 0usize;
    let mut max_step: Option<(f64, usize)> = None;
    loop {
        match rdr.read_record(&mut rec) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                let line = e.position().map_or(layout.data_line, |p| layout.data_line + p.line() as usize);
                return Err(ImportError::NotText { line, detail: e.to_string() });
            }
        }
        let line = rec.position().map_or(layout.data_line, |p| {
            let blank = body_bytes.get(p.byte() as usize..).map_or(0, |b| b.iter().take_while(|&&c| c == b'\n').count());
            layout.data_line + (p.line() as usize).saturating_sub(1) + blank
        });
        let mut fields: Vec<&str> = rec.iter().collect();
        if delim == Delim::Whitespace {
            fields.retain(|f| !f.is_empty());
        }
        while fields.last().is_some_and(|f| f.trim().is_empty()) {
            fields.pop();
        }
        if fields.is_empty() {
            continue;
        }
        rows_read += 1;
        if paired && !sniff::row_pairs_ok(&fields, h) {
            skips.add(line, "ambiguous decimal comma", format!("{} fields under {h} names: cannot pair decimal commas", fields.len()));
            continue;
        }
        let row = Row { fields: &fields, paired };
        let needed: [Option<usize>; 3] = match source {
            Source::Angle(a) => [Some(time), Some(a), None],
            Source::Track { x, y, .. } => [Some(time), Some(x), Some(y)],
        };
        let mut vals = [0.0f64; 3];
        let mut skip: Option<(&str, String)> = None;
        for (slot, j) in vals.iter_mut().zip(needed) {
            let Some(j) = j else { continue };
            let name = name_of(j);
            match row.get(j) {
                None => skip = Some(("short row", format!("{} only, no column '{name}'", plural(row.width(), "field", "fields")))),
                Some(s) => match sniff::parse_cell(&s, dec_comma) {
                    Cell::Value(v) => *slot = v,
                    Cell::Missing(what) => skip = Some((what, format!("{what} in column '{name}'"))),
                    Cell::Infinite => skip = Some(("infinite value", format!("infinite value in column '{name}'"))),
                    Cell::Bad if row.all_text() => skip = Some(("text line", "a text line inside the data".to_owned())),
                    Cell::Bad => return Err(ImportError::NotANumber { line, column: name, text: excerpt(&s, 40) }),
                },
            }
            if skip.is_some() {
                break;
            }
        }
        if let Some((kind, why)) = skip {
            skips.add(line, kind, why);
            continue;
        }
        let [tv, a, b] = vals;
        let t = tv * t_scale;
        if !t.is_finite() {
            // A finite number of minutes can still overflow when turned into seconds.
            skips.add(line, "infinite value", format!("time {} {t_unit} in column '{time_name}' is too large to express in seconds", num(tv)));
            continue;
        }
        if let Some((prev_t, prev_line)) = last {
            if t <= prev_t || t.is_nan() {
                disorder += 1;
                if first_disorder.is_none() {
                    first_disorder = Some((line, t, prev_line, prev_t));
                }
                let (kind, verb) = if t == prev_t { ("duplicate time", "repeats") } else { ("time going backwards", "goes back from") };
                skips.add(line, kind, format!("time {verb} {} s (line {prev_line}) to {} s", num(prev_t), num(t)));
                continue;
            }
            let step = t - prev_t;
            if max_step.is_none_or(|(m, _)| step > m) {
                max_step = Some((step, line));
            }
        }
        last = Some((t, line));
        t_s.push(t);
        raw.push(match source {
            Source::Angle(_) => a,
            Source::Track { px, py, .. } => {
                if -(b - py) < 0.0 {
                    above_pivot += 1;
                }
                (a - px).atan2(-(b - py))
            }
        });
    }

    if disorder > (rows_read / 100).max(2) {
        let (line, t, prev_line, prev_t) = first_disorder.unwrap_or((layout.data_line, f64::NAN, layout.data_line, f64::NAN));
        return Err(ImportError::TimeNotIncreasing { line, column: time_name, t, prev_line, prev_t, out_of_order: disorder });
    }
    if t_s.len() < 2 {
        if rows_read == 0 {
            return Err(ImportError::NoData { header_lines: layout.preamble.len(), last_line: layout.data_line.saturating_sub(1) });
        }
        return Err(ImportError::TooFewRows { rows: t_s.len(), rows_read, line: layout.data_line, first_skip: skips.listed.first().cloned() });
    }

    // Angle unit from the values, if the header did not say.
    let angle_unit = if unit_from_values {
        let max = raw.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let name = match source {
            Source::Angle(a) => name_of(a),
            Source::Track { .. } => String::new(),
        };
        if max > 3.3 {
            notes.push(format!("'{name}' has no unit; values reach {}, beyond π, so read as degrees; set angle_unit to override", num(max)));
            AngleUnit::Deg
        } else {
            notes.push(format!("'{name}' has no unit; values stay within ±{}, so read as radians; set angle_unit if they are degrees", num(max)));
            AngleUnit::Rad
        }
    } else {
        angle_unit
    };
    let phi_rad: Vec<f64> = match source {
        Source::Angle(_) => raw.iter().map(|&v| angle_unit.to_rad(v)).collect(),
        Source::Track { .. } => raw,
    };

    // Notes.
    if let Source::Track { x, y, px, py } = source {
        notes.push(format!(
            "angle computed from the (x, y) track '{}', '{}' about pivot ({}, {}): φ = atan2(x − px, −(y − py)), positive toward +x, y axis up",
            name_of(x),
            name_of(y),
            num(px),
            num(py)
        ));
        if above_pivot * 2 > t_s.len() {
            notes.push("most points lie above the pivot: if the y axis points down (image coordinates), negate y; the angle is otherwise off by π".to_owned());
        }
        if opts.angle_unit.is_some() {
            notes.push("angle_unit ignored for an (x, y) track".to_owned());
        }
    }
    if let Some(&t0) = t_s.first()
        && t0 != 0.0
    {
        notes.push(format!("time starts at {} s; kept as recorded (not shifted to zero)", num(t0)));
    }
    if let (Some((big, big_line)), true) = (max_step, t_s.len() >= 3) {
        let mut steps: Vec<f64> = t_s
            .windows(2)
            .map(|w| match w {
                [a, b] => b - a,
                _ => 0.0,
            })
            .collect();
        let mid = steps.len() / 2;
        let (_, median, _) = steps.select_nth_unstable_by(mid, f64::total_cmp);
        let median = *median;
        if big > 1.5 * median {
            notes.push(format!(
                "uneven time steps: median {} s, largest {} s before line {big_line} (dropped frames or a paused clock?)",
                num(median),
                num(big)
            ));
        }
    }
    let skipped_above = layout.preamble.len().saturating_sub(header.used);
    if let Some(&(ln, first)) = layout.preamble.first()
        && skipped_above > 0
    {
        notes.push(format!("{} above the column names skipped, first: line {ln} '{}'", plural(skipped_above, "line", "lines"), excerpt(first, 40)));
    }

    let mark = match (paired, dec_comma) {
        (true, _) => "decimal comma (the comma also delimits: fields re-paired)",
        (false, true) => "decimal comma",
        (false, false) => "decimal point",
    };
    let mut dialect = vec![delim.describe().to_owned(), mark.to_owned()];
    if decoded.encoding != "UTF-8" {
        dialect.push(decoded.encoding.to_owned());
    }
    if !decoded.line_ends.is_empty() {
        dialect.push(decoded.line_ends.to_owned());
    }
    dialect.push(if layout.preamble.is_empty() { "no header".to_owned() } else { plural(layout.preamble.len(), "header line", "header lines") });

    let report = ImportReport {
        rows_read,
        rows_skipped: skips.count,
        skipped: skips.listed,
        skip_kinds: skips.kinds,
        dialect: dialect.join(", "),
        column_units: cols.iter().map(|c| c.unit.clone().unwrap_or_default()).collect(),
        columns: col_names,
        time_column: time_name,
        angle_column: angle_cols.iter().map(|&j| name_of(j)).collect::<Vec<_>>().join(", "),
        angle_unit,
        time_unit: t_unit.to_owned(),
        candidates,
        pivot: match source {
            Source::Track { px, py, .. } => Some((px, py)),
            Source::Angle(_) => None,
        },
        notes,
    };
    Ok(Measurement { t_s, phi_rad, report })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn imp(s: &str) -> Measurement {
        import_csv(s.as_bytes(), &ImportOptions::default()).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn summary_format() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(1204), "1,204");
        assert_eq!(thousands(1_234_567), "1,234,567");
        let r = ImportReport {
            rows_read: 1204,
            rows_skipped: 3,
            skip_kinds: vec![("NaN".into(), 3)],
            time_column: "Time (s)".into(),
            angle_column: "θ".into(),
            angle_unit: AngleUnit::Deg,
            time_unit: "s".into(),
            ..Default::default()
        };
        assert_eq!(r.summary(), "1,204 rows, time from 'Time (s)', angle from 'θ' in degrees, 3 rows skipped (3 NaN)");
    }

    #[test]
    fn settings_line_and_title_lines_above_the_names() {
        // The rotary record's original layout: a settings header with its numeric line, then data.
        let m = imp("trigger_start_deg, sample_rate, duration_sec\n90, 1000, 5\nt_s,angle_deg\n0,-90.36\n0.001,-90.64\n");
        assert_eq!(m.t_s, [0.0, 0.001]);
        assert_eq!(m.report.columns, ["t_s", "angle_deg"]);
        assert!(m.report.notes.iter().any(|n| n.starts_with("2 lines above the column names skipped, first: line 1")));
        // Logger Pro with title lines above names / short names / units.
        let m = imp("Vernier Format 2\nRun.cmbl 3/4/2021 10:15:02 .\nLatest\nTime\tAngle\nt\tθ\ns\trad\n0\t0.1\n0.05\t0.09\n");
        assert_eq!(m.report.columns, ["Time", "Angle"]);
        assert_eq!(m.report.angle_unit, AngleUnit::Rad);
        assert_eq!(m.report.dialect, "tab-delimited, decimal point, 6 header lines");
        let m = imp("Latest: Time (s),Latest: Angle (°)\n0,1\n1,2\n");
        assert_eq!(m.report.time_column, "Latest: Time (s)");
        assert_eq!(m.report.angle_unit, AngleUnit::Deg);
    }

    #[test]
    fn encodings_through_import() {
        let mut b = Vec::new();
        for u in "t_s\tphi_deg\n0\t1\n1\t2\n".encode_utf16() {
            b.extend_from_slice(&u.to_le_bytes());
        }
        let m = import_csv(&b, &ImportOptions::default()).unwrap();
        assert_eq!(m.t_s, [0.0, 1.0]);
        assert!(m.report.dialect.contains("UTF-16 LE (no BOM)"));
        let m = import_csv(b"Time (s);Angle (\xB0)\n0;1,5\n1;2,5\n", &ImportOptions::default()).unwrap();
        assert_eq!(m.report.columns, ["Time (s)", "Angle (°)"]);
        assert_eq!(m.report.angle_unit, AngleUnit::Deg);
        assert!((m.phi_rad[0] - 1.5f64.to_radians()).abs() < 1e-15);
        assert!(m.report.dialect.contains("Windows-1252"));
    }

    #[test]
    fn aligned_whitespace_table_unicode_minus_greek_phi() {
        let m = imp("   t      phi_deg\n   0.0    \u{2212}1.0\n   0.1     2.0\n");
        assert_eq!(m.report.dialect, "whitespace-delimited, decimal point, 1 header line");
        assert!((m.phi_rad[0] + 1f64.to_radians()).abs() < 1e-15);
        let m = imp("t\tφ\n0\t1\n1\t2\n");
        assert_eq!(m.report.angle_unit, AngleUnit::Deg);
    }

    #[test]
    fn track_notes() {
        let opts = ImportOptions { pivot_xy: Some((0.0, 0.0)), ..Default::default() };
        // Image coordinates: y grows downward, so the bob is "above" the pivot.
        let m = import_csv(b"t,x,y\n0,0.1,1.0\n1,0.0,1.0\n", &opts).unwrap();
        assert!(m.report.notes.iter().any(|n| n.contains("y axis points down")));
        assert!((m.phi_rad[1] - std::f64::consts::PI).abs() < 1e-12);
        let m = import_csv(b"t,angle_rad\n0,0.1\n1,0.2\n", &opts).unwrap();
        assert!(m.report.notes.iter().any(|n| n == "pivot_xy ignored: no columns named x and y"));
    }

    #[test]
    fn no_panics_on_small_inputs() {
        let pieces: [&[u8]; 12] = [b"t", b",", b";", b"\t", b"\n", b"\r", b"\"", b"1", b".5", b"NaN", b"\xEF\xBB\xBF", b"\xFF\xFE"];
        let mut seed = 12345u64;
        for _ in 0..5000 {
            let mut b = Vec::new();
            for _ in 0..(seed % 24) {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                b.extend_from_slice(pieces.get((seed >> 33) as usize % pieces.len()).copied().unwrap_or(b""));
            }
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
            for opts in
                [ImportOptions::default(), ImportOptions { time_column: Some(1), angle_column: Some(0), pivot_xy: Some((1.0, 1.0)), ..Default::default() }]
            {
                if let Ok(m) = import_csv(&b, &opts) {
                    assert!(m.t_s.len() >= 2 && m.t_s.windows(2).all(|w| w[1] > w[0]));
                }
            }
        }
    }
}
