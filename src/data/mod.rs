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
//!    names. Below it every non-blank line is a row. A line of values under a line of keys, with as
//!    many fields as keys and over data of another width, is a settings header, not the first row.
//!
//!    **Settings** above the data: a line of keys over a line of values
//!    (`trigger_start_deg, sample_rate, duration_sec` / `45, 1000, 5`) or `key: value` /
//!    `key = value` lines (`Sample rate: 200 Hz`, `dt = 4 ms`). A sampling rate (Hz) or interval (s)
//!    among them gives the time of a record with no time column; a duration is checked against it.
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
//!   t/time (and a few translations). A single data column under a stated sampling rate: t = row
//!   index / rate (s). If none is marked but the first column increases, it is used; else a column
//!   rising by a steady step; else a stated rate; a note says which. Otherwise
//!   [`ImportError::NoTimeColumn`]: no sampling rate is ever invented.
//! - **Time unit**: [`ImportOptions::time_unit`], else the header's, else for whole-number stamps
//!   stepping by at least 1 the unit among s, ms, µs that makes the sampling plausible for a pendulum
//!   (1 Hz–10 kHz, a record of 0.5 s to a day), the rate nearest 100 Hz of several (steps of
//!   thousands and more: µs; of about 1–100: ms), with a note; none plausible (ten rows or more):
//!   [`ImportError::TimeUnitUnclear`]. Otherwise seconds, with a note.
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
//!   toward +x, with the y axis pointing up (Tracker's default). Used when no angle column is named,
//!   or when the named one is empty or constant (a note says so). Without a pivot, the pivot is the
//!   centre of the circle fitted to the track ([`fit_circle`]: Kåsa, then Gauss–Newton on the
//!   distances), reported in [`ImportReport::circle`] and the notes (radius, RMS scatter of distance −
//!   radius); points above that centre mean the y axis points down, and φ = atan2(x − px, y − py).
//!   A track off a circle (scatter over 5 % of the radius) or too short an arc to place the pivot:
//!   [`ImportError::PivotNeeded`].
//! - **Angular velocity only** (phyphox gyroscope files): `phi_rad` is left empty (not integrated:
//!   the start angle is unknown and the integral drifts) and [`Measurement::omega_rad_s`] holds the
//!   axis that oscillates most (largest variance about its mean, in rad/s); magnitudes (`Absolute`)
//!   and, beside signed axes, never-negative columns are left out; the notes say which and why. Only
//!   a magnitude: [`ImportError::AngularVelocityOnly`].
//! - **No names, or names that mislead** (`x y dx dy` or `X,Y,X',Y'` whose "x" rises by a steady
//!   step; bare columns): decided from the content where unambiguous — a column rising by a steady
//!   step is the time; two columns whose points stay at one distance from a point are a track; one
//!   column swinging through zero is the angle, beside a radius (hardly changes) or uncertainties
//!   (small, positive, not oscillating). The notes say what was decided and which option overrides
//!   it; when the content does not decide, [`ImportError::NoAngleColumn`] lists the candidates.
//! - **Bad cells**: an empty, `NaN`, `N/A` or infinite cell in the time or angle column skips the row
//!   (counted, the first 20 listed with line numbers); so does a row too short to hold them, and a
//!   row that is all text. A cell that cannot be read as a number in a numeric row is an error
//!   ([`ImportError::NotANumber`]) naming the line and column. Other columns are never read,
//!   but one: a tracker's **quality** column (named `quality` or `confidence`, no unit; the
//!   layout `t_s,x_px,y_px,phi_deg,quality` that `pendulum track` and the page's video tracker
//!   write) skips every row whose quality is below [`TRACK_DOUBTFUL_BELOW`] (kind
//!   "doubtful track point": a hand over the bob, heavy blur), as a lost frame's `NaN` is
//!   skipped. A doubtful position kept would be a confident wrong angle to the fit; skipped, it
//!   is a short gap in the record.
//! - At least two rows must remain ([`ImportError::TooFewRows`]).
//!
//! Nothing here panics on any input, and the work is linear in the input size.
//!
//! # Summary examples
//! - `2,330 rows, time from 't_s', angle from 'angle_rad' in radians, no rows skipped`
//! - `1,204 rows, time from 'Time (s)', angle from 'θ' in degrees, 3 rows skipped (3 NaN)`
//! - `6 rows, time from 't_ms' in ms, angle from 'angle_rad' in radians, 1 row skipped (1 duplicate time)`
//! - `5 rows, time from 't', angle from track (x, y) about pivot (0, 0.5) in radians, no rows skipped`
//! - `240 rows, time from 't', angle from track (x, y) about fitted pivot (0.1200, 0.9467) in radians, no rows skipped`
//! - `5,000 rows, time from the sample rate 1000 Hz, angle from 'column 1' in degrees, no rows skipped`
//! - `500 rows, time from 'Time (s)', angular velocity from 'Gyroscope z (rad/s)' in rad/s (no angle), no rows skipped`

mod columns;
mod content;
mod decode;
mod finish;
mod meta;
mod rows;
mod sniff;
mod source;

use std::borrow::Cow;
use std::fmt;

use serde::{Deserialize, Serialize};

use columns::Column;
pub(crate) use content::significant;
pub use content::{CircleFit, fit_circle};
use sniff::{Delim, LineKind};
use source::{Source, TimeSource};

/// A tracked point of quality below this is **doubtful** (a hand over the bob, heavy blur, a
/// coverage that cannot be the bob's): the video tracker (`crate::track`, which re-exports it as
/// `DOUBTFUL_BELOW`) counts it doubtful and leaves it out of the pivot fit by default, the page
/// draws it amber, and the importer skips it when it reads a track's quality column
/// (`t_s,x_px,y_px,phi_deg,quality`). The one definition of "doubtful".
pub const TRACK_DOUBTFUL_BELOW: f64 = 0.5;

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
    /// zero straight down, positive toward +x, y axis up. `None` = found by fitting the circle
    /// the track moves on.
    pub pivot_xy: Option<(f64, f64)>,
    /// Unit of the time column, overriding the header and the integer-step rule; `None` =
    /// automatic (see module doc).
    pub time_unit: Option<TimeUnit>,
    /// Larger input is refused with [`ImportError::TooLarge`]. Default 64 MiB.
    pub max_bytes: usize,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions { time_column: None, angle_column: None, angle_unit: None, pivot_xy: None, time_unit: None, max_bytes: 64 * 1024 * 1024 }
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

/// Unit of a time column ([`ImportOptions::time_unit`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum TimeUnit {
    /// Seconds.
    S,
    /// Milliseconds.
    Ms,
    /// Microseconds.
    Us,
}

impl TimeUnit {
    /// Seconds per unit.
    pub fn factor(self) -> f64 {
        match self {
            TimeUnit::S => 1.0,
            TimeUnit::Ms => 1e-3,
            TimeUnit::Us => 1e-6,
        }
    }
    /// "s", "ms" or "µs", as in [`ImportReport::time_unit`].
    pub fn label(self) -> &'static str {
        match self {
            TimeUnit::S => "s",
            TimeUnit::Ms => "ms",
            TimeUnit::Us => "µs",
        }
    }
    /// Reads "s", "ms", "us" or "µs" (the CLI's `--time-unit`).
    pub fn parse(s: &str) -> Option<TimeUnit> {
        match s.trim() {
            "s" | "sec" => Some(TimeUnit::S),
            "ms" => Some(TimeUnit::Ms),
            "us" | "µs" | "μs" => Some(TimeUnit::Us),
            _ => None,
        }
    }
}

/// An imported record: an angle record (`phi_rad` filled, `omega_rad_s` empty) or an
/// angular-velocity-only record (`phi_rad` empty, `omega_rad_s` filled).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    /// Time in seconds, strictly increasing, as recorded (not shifted to start at zero).
    pub t_s: Vec<f64>,
    /// Angle from the downward vertical, radians; empty for an angular-velocity-only record.
    pub phi_rad: Vec<f64>,
    /// Angular velocity, rad/s, for an angular-velocity-only record (a phone's gyroscope axis);
    /// empty for an angle record.
    #[serde(default)]
    pub omega_rad_s: Vec<f64>,
    pub report: ImportReport,
}

/// What the importer did. All strings taken from the file (`columns`, column names, reasons) are
/// plain text as read: display them as text, never as markup.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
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
    /// The time column's name; "" when the time comes from a sample rate ([`time_rate_hz`](Self::time_rate_hz)).
    pub time_column: String,
    /// The angle column's name; for an (x, y) track "x, y" (the two names); "" for an
    /// angular-velocity-only record.
    pub angle_column: String,
    /// The angular velocity column of an angular-velocity-only record.
    pub omega_column: Option<String>,
    /// Sample rate, Hz, when the time was taken from a rate stated above the data (t = row index / rate).
    pub time_rate_hz: Option<f64>,
    /// The unit the angle column was read in (radians for a track).
    pub angle_unit: AngleUnit,
    /// "s", "ms", "µs", "ns" or "min".
    pub time_unit: String,
    /// Angle-column candidates, best first, when there was more than one (the first was taken).
    pub candidates: Vec<usize>,
    /// The pivot used when the angle came from an (x, y) track, in the track's units.
    pub pivot: Option<(f64, f64)>,
    /// The circle fitted to the track when the pivot was not given.
    pub circle: Option<CircleFit>,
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
        let mut s = match self.time_rate_hz {
            Some(hz) => format!("{}, time from the sample rate {} Hz", plural(self.rows_read, "row", "rows"), num(hz)),
            None => format!("{}, time from '{}'", plural(self.rows_read, "row", "rows"), self.time_column),
        };
        if self.time_unit != "s" {
            s.push_str(&format!(" in {}", self.time_unit));
        }
        match (&self.omega_column, self.pivot, &self.circle) {
            (Some(w), _, _) => s.push_str(&format!(", angular velocity from '{w}' in rad/s (no angle)")),
            (None, Some((px, py)), Some(_)) => {
                s.push_str(&format!(", angle from track ({}) about fitted pivot ({}, {}) in radians", self.angle_column, content::sig(px), content::sig(py)))
            }
            (None, Some((px, py)), None) => {
                s.push_str(&format!(", angle from track ({}) about pivot ({}, {}) in radians", self.angle_column, num(px), num(py)))
            }
            (None, None, _) => s.push_str(&format!(", angle from '{}' in {}", self.angle_column, self.angle_unit.name())),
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
    TooLarge {
        bytes: usize,
        max: usize,
    },
    NotText {
        line: usize,
        detail: String,
    },
    Empty,
    NoData {
        header_lines: usize,
        last_line: usize,
    },
    TooFewRows {
        rows: usize,
        rows_read: usize,
        line: usize,
        first_skip: Option<(usize, String)>,
    },
    ColumnOutOfRange {
        option: &'static str,
        index: usize,
        columns: usize,
    },
    SameColumn {
        index: usize,
        name: String,
    },
    NoTimeColumn {
        columns: Vec<String>,
    },
    /// No angle column; `candidates`: the columns the content could not decide between.
    NoAngleColumn {
        columns: Vec<String>,
        candidates: Vec<usize>,
    },
    /// Angular velocity given only as a magnitude (no signed axis).
    AngularVelocityOnly {
        columns: Vec<String>,
    },
    /// An (x, y) track whose pivot could not be found from it (`why`).
    PivotNeeded {
        x: String,
        y: String,
        why: String,
    },
    /// Whole-number time stamps without a unit that no unit makes a plausible sampling.
    TimeUnitUnclear {
        column: String,
        step: f64,
    },
    CountsNeedUnit {
        column: String,
    },
    AmbiguousDecimalComma {
        line: usize,
        fields: usize,
        names: usize,
    },
    NotANumber {
        line: usize,
        column: String,
        text: String,
    },
    TimeNotIncreasing {
        line: usize,
        column: String,
        t: f64,
        prev_line: usize,
        prev_t: f64,
        out_of_order: usize,
    },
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
                "no time column: none of {} is named or unit-marked as time, and no column rises by a steady step; choose one with time_column (--time-column INDEX); a sampling rate is used only when the file states one above the data (e.g. 'sample_rate: 1000')",
                quoted_list(columns)
            ),
            NoAngleColumn { columns, candidates } => {
                write!(f, "no angle column: none of {} is named as an angle (θ, φ, angle) or has an angle unit (rad, deg, °)", quoted_list(columns))?;
                if candidates.is_empty() {
                    write!(f, "; choose one with angle_column (--angle-column INDEX)")
                } else {
                    let c: Vec<String> = candidates.iter().take(12).map(|&j| format!("{j} ('{}')", columns.get(j).map_or("?", String::as_str))).collect();
                    write!(
                        f,
                        ", and the content does not decide it; candidates (0-based index): {}; choose one with angle_column (--angle-column INDEX), or, if two of them are an (x, y) track, give the pivot with pivot_xy (--pivot X,Y)",
                        c.join(", ")
                    )
                }
            }
            AngularVelocityOnly { columns } => write!(
                f,
                "the file holds angular velocity only as a magnitude ({}), with no signed axis, and no angle: export the gyroscope's x, y and z axes, or an angle (e.g. video tracking)",
                quoted_list(columns)
            ),
            PivotNeeded { x, y, why } => write!(
                f,
                "columns '{x}' and '{y}' are a position track, not an angle, and the pivot cannot be found from the track ({why}): give the pivot position with pivot_xy (--pivot X,Y, in the track's units), or choose an angle column with angle_column (--angle-column INDEX)"
            ),
            TimeUnitUnclear { column, step } => write!(
                f,
                "column '{column}' holds whole-number time stamps without a unit, stepping by {}: as s, ms or µs none gives a pendulum's sampling (1 Hz to 10 kHz over at least 0.5 s); set time_unit (--time-unit s|ms|us)",
                num(*step)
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
                if let Some(p @ (pl, _, pline)) = pending {
                    // A line of values under a line of keys, above data of another width, is a
                    // settings header (`sample_rate` / `1000`), not the first row.
                    let settings = preamble.last().is_some_and(|&(kl, keys): &(usize, &str)| {
                        kl + 1 == pl && {
                            let below: Vec<usize> = text
                                .get(offset..)
                                .unwrap_or("")
                                .split('\n')
                                .filter(|l| sniff::classify_line(l) == LineKind::Numeric)
                                .take(5)
                                .map(meta::rough_width)
                                .collect();
                            meta::is_values_line(keys, pline, &below)
                        }
                    });
                    if !settings {
                        found = Some(p);
                        break;
                    }
                    preamble.push((pl, pline));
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

/// The decoded text as sniffed: where the data start, the settings above them, the delimiter and
/// the header.
struct Text<'a> {
    layout: Layout<'a>,
    meta: meta::Meta,
    delim: Delim,
    /// The modal field count of the sample data lines.
    width: usize,
    header: Header,
    /// The header's column names, an Excel text marker removed (empty when the file has none).
    names: Vec<String>,
    /// The sample data lines split at the delimiter.
    sample_rows: Vec<Vec<String>>,
    /// The text from the first data line on (tabs made spaces under a whitespace delimiter).
    body: Cow<'a, str>,
}

/// Stage 1, the text: takes the decoded text; returns where the data start, the settings above
/// them, the delimiter, the header and the column names. Notes the settings and a removed Excel
/// text marker; [`ImportError::Empty`] or [`ImportError::NoData`] when no line holds data.
fn sniff_text<'a>(text: &'a str, notes: &mut Vec<String>) -> Result<Text<'a>, ImportError> {
    let layout = locate(text)?;
    // Settings above the data; a settings line right above the data is not a line of names.
    let meta = meta::Meta::parse(&layout.preamble);
    let names_line = layout.preamble.last().filter(|(ln, _)| !meta.lines.contains(ln));
    let (delim, width) = sniff::choose_delimiter(&layout.sample, names_line.map(|p| p.1));
    let header = if names_line.is_some() { read_header(&layout.preamble, delim) } else { read_header(&[], delim) };
    if !meta.entries.is_empty() {
        notes.push(format!("settings above the data: {}", meta.describe()));
    }
    let mut names = header.names.clone();
    if names.iter().any(|n| n.starts_with('\'')) {
        notes.push("Excel text marker ' removed from column names".to_owned());
    }
    for n in &mut names {
        if let Some(s) = n.strip_prefix('\'') {
            *n = s.trim().to_owned();
        }
    }
    let sample_rows = layout.sample.iter().map(|l| sniff::split_line(l, delim)).collect();
    let body_str = text.get(layout.data_offset..).unwrap_or("");
    let body = if delim == Delim::Whitespace && body_str.contains('\t') { Cow::Owned(body_str.replace('\t', " ")) } else { Cow::Borrowed(body_str) };
    Ok(Text { layout, meta, delim, width, header, names, sample_rows, body })
}

/// How the numbers are written.
#[derive(Clone, Copy, Debug)]
struct Mark {
    /// The comma is both the delimiter and the decimal mark: every value is two fields, re-joined.
    paired: bool,
    /// Decimal comma (always so when `paired`).
    dec_comma: bool,
}

/// Stage 2, the decimal mark: takes the sniffed text; returns the decimal mark and whether a comma
/// delimiter splits every value in two. Notes either choice when it is not the plain one;
/// [`ImportError::AmbiguousDecimalComma`] when the rows hold more fields than there are names,
/// mostly integers, and not exactly paired.
fn decimal_mark(text: &Text<'_>, notes: &mut Vec<String>) -> Result<Mark, ImportError> {
    let (sample_rows, width) = (&text.sample_rows, text.width);
    let h = text.names.len();
    let mut paired = false;
    let wider = sample_rows.iter().filter(|r| r.len() > h).count();
    if text.delim == Delim::Comma && h >= 1 && wider > 0 {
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
                return Err(ImportError::AmbiguousDecimalComma { line: text.layout.data_line, fields, names: h });
            }
        }
    }
    let (dec_comma, mixed) = if paired { (true, false) } else { sniff::decimal_comma(sample_rows) };
    if mixed {
        notes.push("both decimal commas and decimal points seen; commas read as decimal marks".to_owned());
    }
    Ok(Mark { paired, dec_comma })
}

/// The columns as understood from the header.
struct Table {
    cols: Vec<Column>,
    /// Each column's name ("column 3" where the file has none), as reported.
    names: Vec<String>,
    /// Values per data row (the modal field count, halved when fields are re-paired).
    data_width: usize,
    /// The file has no column names.
    unnamed: bool,
}

impl Table {
    /// Number of columns.
    fn ncols(&self) -> usize {
        self.cols.len()
    }
    /// Column `j`'s name, for notes and messages.
    fn name_of(&self, j: usize) -> String {
        self.cols.get(j).map_or_else(|| format!("column {}", j + 1), |c| c.name.clone())
    }
}

/// Stage 3, the columns: takes the sniffed text and its decimal mark; returns every column (as many
/// as there are names or values per row, whichever is more) classified by its name and unit.
/// [`ImportError::ColumnOutOfRange`] when `time_column` or `angle_column` is past the last one.
fn classify_columns(text: &Text<'_>, mark: Mark, opts: &ImportOptions) -> Result<Table, ImportError> {
    let data_width = if mark.paired { text.width / 2 } else { text.width };
    let ncols = text.names.len().max(data_width).max(1);
    let cols: Vec<Column> = (0..ncols)
        .map(|j| {
            let name = text.names.get(j).filter(|n| !n.is_empty()).cloned().unwrap_or_else(|| format!("column {}", j + 1));
            let unit = text.header.units.as_ref().and_then(|u| u.get(j)).map(String::as_str);
            let short: Vec<&str> = text.header.short.as_ref().and_then(|s| s.get(j)).map(String::as_str).into_iter().collect();
            columns::classify(&name, unit, &short)
        })
        .collect();
    let names: Vec<String> = cols.iter().map(|c| c.name.clone()).collect();
    for (opt, v) in [("time_column", opts.time_column), ("angle_column", opts.angle_column)] {
        if let Some(index) = v
            && index >= ncols
        {
            return Err(ImportError::ColumnOutOfRange { option: opt, index, columns: ncols });
        }
    }
    Ok(Table { cols, names, data_width, unnamed: text.names.is_empty() })
}

/// Imports a record. See the module documentation for every rule applied.
pub fn import_csv(bytes: &[u8], opts: &ImportOptions) -> Result<Measurement, ImportError> {
    if bytes.len() > opts.max_bytes {
        return Err(ImportError::TooLarge { bytes: bytes.len(), max: opts.max_bytes });
    }
    // The stages, in order; each adds its notes, and the first error ends the import.
    let decoded = decode::decode(bytes)?;
    let mut notes = decoded.notes.clone();
    let text = sniff_text(&decoded.text, &mut notes)?;
    let mark = decimal_mark(&text, &mut notes)?;
    let table = classify_columns(&text, mark, opts)?;
    let profile = rows::profile(&text, mark, table.ncols());
    let decider = source::Decider { opts, table: &table, profile: &profile, rate: text.meta.sample_rate() };
    let choice = decider.choose_source(&mut notes)?;
    let time = decider.choose_time(choice.source, choice.early_time, &mut notes)?;
    let header_unit = decider.header_angle_unit(choice.source, &mut notes)?;
    let quality = table.cols.iter().position(|c| c.kind == columns::Kind::Quality);
    let rows = rows::read_rows(&text, &rows::Plan { mark, source: choice.source, time: &time, table: &table, quality })?;
    let angle_unit = finish::angle_unit(header_unit, choice.source, &rows, &table, &mut notes);
    let record = finish::record(choice.source, &rows, angle_unit, &table, opts, &mut notes)?;
    finish::closing_notes(&text, &time, &rows, &mut notes);

    let report = ImportReport {
        rows_read: rows.rows_read,
        rows_skipped: rows.skips.count,
        skipped: rows.skips.listed,
        skip_kinds: rows.skips.kinds,
        dialect: finish::dialect(&text, mark, &decoded),
        column_units: table.cols.iter().map(|c| c.unit.clone().unwrap_or_default()).collect(),
        angle_column: match choice.source {
            Source::Omega { .. } => String::new(),
            _ => choice.source.columns().iter().map(|&j| table.name_of(j)).collect::<Vec<_>>().join(", "),
        },
        omega_column: match choice.source {
            Source::Omega { col, .. } => Some(table.name_of(col)),
            _ => None,
        },
        columns: table.names,
        time_column: time.name,
        time_rate_hz: match &time.source {
            TimeSource::Rate(r) => Some(r.hz),
            TimeSource::Column(_) => None,
        },
        angle_unit,
        time_unit: time.unit.to_owned(),
        candidates: choice.candidates,
        pivot: record.pivot,
        circle: record.circle,
        notes,
    };
    Ok(Measurement { t_s: rows.t_s, phi_rad: record.phi_rad, omega_rad_s: record.omega_rad_s, report })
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
        assert!(
            m.report.notes.iter().any(|n| n == "settings above the data: trigger_start_deg = 90, sample_rate = 1000, duration_sec = 5 (lines 1–2)"),
            "{:?}",
            m.report.notes
        );
        assert!(m.report.notes.iter().any(|n| n.starts_with("the settings' sample_rate = 1000 (line 2) is not used: the time comes from column 't_s'")));
        assert_eq!(m.report.time_rate_hz, None);
        // The same settings over one bare angle column: the time is index / rate.
        let m = imp("trigger_start_deg, sample_rate, duration_sec\n90, 1000, 0.003\n-90.36\n-90.64\n-90.9\n");
        assert_eq!(m.t_s, [0.0, 0.001, 0.002]);
        assert_eq!(m.report.time_rate_hz, Some(1000.0));
        assert_eq!(m.report.summary(), "3 rows, time from the sample rate 1000 Hz, angle from 'column 1' in degrees, no rows skipped");
        assert!(m.report.notes.iter().any(|n| n == "3 rows at 1000 Hz last 0.003 s, as the settings' duration_sec = 0.003"), "{:?}", m.report.notes);
        // A time-unit override on the header's unit, said in a note.
        let opts = ImportOptions { time_unit: Some(TimeUnit::Ms), ..Default::default() };
        let m = import_csv(b"t_s,angle_deg\n0,1\n10,2\n", &opts).unwrap();
        assert_eq!(m.t_s, [0.0, 0.01]);
        assert!(m.report.notes.iter().any(|n| n == "time unit set to ms by the caller; the header says s"));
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
    fn a_trackers_doubtful_rows_are_skipped() {
        // The tracker's own layout: a lost frame (NaN) and a doubtful one (quality 0.31) skipped.
        let csv = "t_s,x_px,y_px,phi_deg,quality\n0.0,1,2,5.0,0.95\n0.1,NaN,NaN,NaN,0.000\n0.2,1,2,4.0,0.31\n0.3,1,2,3.0,0.50\n0.4,1,2,2.0,0.9\n";
        let m = imp(csv);
        assert_eq!(m.t_s, [0.0, 0.3, 0.4]);
        assert_eq!(m.report.angle_column, "phi_deg");
        assert_eq!(m.report.skip_kinds, [("NaN".to_owned(), 1), ("doubtful track point".to_owned(), 1)]);
        assert_eq!(m.report.skipped[1], (4, "track quality 0.31 in column 'quality' is below 0.5".to_owned()));
        assert!(m.report.summary().ends_with("2 rows skipped (1 NaN, 1 doubtful track point)"), "{}", m.report.summary());
        // A quality cell that is empty keeps its row; a column named quality with a unit is not one.
        let m = imp("t_s,phi_deg,quality\n0,1,\n1,2,0.2\n2,3,1\n");
        assert_eq!(m.t_s, [0.0, 2.0]);
        let m = imp("t_s,phi_deg,quality (%)\n0,1,20\n1,2,0.2\n");
        assert_eq!(m.t_s, [0.0, 1.0]);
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
            for opts in [
                ImportOptions::default(),
                ImportOptions { time_column: Some(1), angle_column: Some(0), pivot_xy: Some((1.0, 1.0)), ..Default::default() },
                ImportOptions { time_unit: Some(TimeUnit::Us), ..Default::default() },
            ] {
                if let Ok(m) = import_csv(&b, &opts) {
                    assert!(m.t_s.len() >= 2 && m.t_s.windows(2).all(|w| w[1] > w[0]));
                    assert!(m.phi_rad.len() == m.t_s.len() || (m.phi_rad.is_empty() && m.omega_rad_s.len() == m.t_s.len()));
                }
            }
        }
    }
}
