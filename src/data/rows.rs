//! Reading the data rows: a row's fields (decimal-comma pairs re-joined), the profile of the first
//! rows that the column decisions are made from, and the full read of the time and angle columns,
//! with skipped rows counted and the time order checked.

use std::borrow::Cow;

use super::sniff::{self, Cell, Delim};
use super::source::{Source, TimeChoice, TimeSource};
use super::{ImportError, MAX_SKIPPED_LISTED, Mark, Table, Text, content, excerpt, num, plural};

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
pub(super) struct Skips {
    pub(super) count: usize,
    pub(super) listed: Vec<(usize, String)>,
    pub(super) kinds: Vec<(String, usize)>,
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

/// A record's fields: empty ones dropped under a whitespace delimiter, trailing empty ones dropped.
fn record_fields(rec: &csv::StringRecord, delim: Delim) -> Vec<&str> {
    let mut fields: Vec<&str> = rec.iter().collect();
    if delim == Delim::Whitespace {
        fields.retain(|f| !f.is_empty());
    }
    while fields.last().is_some_and(|f| f.trim().is_empty()) {
        fields.pop();
    }
    fields
}

/// The content of the first rows, which the column decisions are made from.
pub(super) struct Profile {
    /// The first [`content::PROFILE_ROWS`] rows of the first [`content::PROFILE_COLS`] columns,
    /// column by column (NaN where a cell is missing or not a number).
    pub(super) columns: Vec<Vec<f64>>,
    /// Each profiled column's statistics.
    pub(super) stats: Vec<content::Stats>,
    /// The first column's values increase over the sample lines (two or more of them).
    pub(super) first_increasing: bool,
}

/// Stage 4, the profile: takes the sniffed text, its decimal mark and the number of columns;
/// returns the first rows column by column, each column's statistics, and whether the first
/// column increases over the sample lines. Bounded work; never fails.
pub(super) fn profile(text: &Text<'_>, mark: Mark, ncols: usize) -> Profile {
    let columns = profile_rows(text.body.as_bytes(), text.delim, mark, ncols.min(content::PROFILE_COLS));
    let stats = columns.iter().map(|c| content::stats(c)).collect();
    Profile { columns, stats, first_increasing: first_increasing(&text.sample_rows, mark) }
}

/// The first [`content::PROFILE_ROWS`] data rows, column by column (NaN where a cell is missing
/// or not a number), for the decisions made from the content.
fn profile_rows(body: &[u8], delim: Delim, mark: Mark, ncols: usize) -> Vec<Vec<f64>> {
    let mut out = vec![Vec::new(); ncols];
    let mut rdr = sniff::reader(body, delim);
    let mut rec = csv::StringRecord::new();
    let mut rows = 0usize;
    while rows < content::PROFILE_ROWS {
        match rdr.read_record(&mut rec) {
            Ok(true) => {}
            _ => break,
        }
        let fields = record_fields(&rec, delim);
        if fields.is_empty() {
            continue;
        }
        let row = Row { fields: &fields, paired: mark.paired };
        for (j, col) in out.iter_mut().enumerate() {
            col.push(match row.get(j).map(|s| sniff::parse_cell(&s, mark.dec_comma)) {
                Some(Cell::Value(v)) => v,
                _ => f64::NAN,
            });
        }
        rows += 1;
    }
    out
}

/// Whether the first column's values increase strictly over the sample lines, at least two of them.
fn first_increasing(sample_rows: &[Vec<String>], mark: Mark) -> bool {
    let mut last = f64::NEG_INFINITY;
    let mut n = 0usize;
    let mut ok = true;
    for r in sample_rows {
        let refs: Vec<&str> = r.iter().map(String::as_str).collect();
        let row = Row { fields: &refs, paired: mark.paired };
        if let Some(Cell::Value(v)) = row.get(0).map(|s| sniff::parse_cell(&s, mark.dec_comma)) {
            ok &= v > last;
            last = v;
            n += 1;
        }
    }
    ok && n >= 2
}

/// The skip kind of a row a tracker marked doubtful.
const DOUBTFUL_SKIP: &str = "doubtful track point";

/// What to read from every row.
pub(super) struct Plan<'a> {
    pub(super) mark: Mark,
    pub(super) source: Source,
    pub(super) time: &'a TimeChoice,
    pub(super) table: &'a Table,
    /// A tracker's quality column: rows whose quality is below
    /// [`super::TRACK_DOUBTFUL_BELOW`] are skipped (a missing or unreadable cell keeps the row).
    pub(super) quality: Option<usize>,
}

/// The rows as read.
pub(super) struct Rows {
    /// Data rows met (non-blank lines below the header), imported or not.
    pub(super) rows_read: usize,
    pub(super) skips: Skips,
    /// Time of every accepted row, s, strictly increasing.
    pub(super) t_s: Vec<f64>,
    /// The angle (or angular velocity, or track x) of every accepted row, as read.
    pub(super) raw: Vec<f64>,
    /// The track's y of every accepted row; empty unless the source is a track.
    pub(super) raw_y: Vec<f64>,
    /// The largest time step and the line it ends on.
    pub(super) max_step: Option<(f64, usize)>,
}

/// One row's cells as read.
enum Cells {
    /// The time (or 0 under a sample rate), the angle (or x), and y (or 0).
    Values([f64; 3]),
    /// The row is skipped: its kind and the reason.
    Skip(&'static str, String),
}

/// Reads the cells of the columns `needed` (time, angle or x, y; a `None` slot stays 0) from
/// `row`, at `line`: the values, or why the row is skipped (too short, a missing or infinite
/// value, a text line). [`ImportError::NotANumber`] for a cell that cannot be read in a numeric row.
fn read_cells(row: &Row<'_>, needed: [Option<usize>; 3], dec_comma: bool, line: usize, table: &Table) -> Result<Cells, ImportError> {
    let mut vals = [0.0f64; 3];
    for (slot, j) in vals.iter_mut().zip(needed) {
        let Some(j) = j else { continue };
        let name = table.name_of(j);
        let (kind, why) = match row.get(j) {
            None => ("short row", format!("{} only, no column '{name}'", plural(row.width(), "field", "fields"))),
            Some(s) => match sniff::parse_cell(&s, dec_comma) {
                Cell::Value(v) => {
                    *slot = v;
                    continue;
                }
                Cell::Missing(what) => (what, format!("{what} in column '{name}'")),
                Cell::Infinite => ("infinite value", format!("infinite value in column '{name}'")),
                Cell::Bad if row.all_text() => ("text line", "a text line inside the data".to_owned()),
                Cell::Bad => return Err(ImportError::NotANumber { line, column: name, text: excerpt(&s, 40) }),
            },
        };
        return Ok(Cells::Skip(kind, why));
    }
    Ok(Cells::Values(vals))
}

/// Time-order bookkeeping over the rows read.
#[derive(Default)]
struct Order {
    /// The last accepted (time, line).
    last: Option<(f64, usize)>,
    /// The first row out of order: (line, time, previous line, previous time).
    first_disorder: Option<(usize, f64, usize, f64)>,
    /// Rows out of order (duplicate or backward times).
    disorder: usize,
    /// The largest step between accepted times, and the line it ends on.
    max_step: Option<(f64, usize)>,
}

impl Order {
    /// Accepts time `t` at `line` when it comes after the last accepted one; else counts the row
    /// out of order, records it in `skips` and returns false.
    fn accept(&mut self, t: f64, line: usize, skips: &mut Skips) -> bool {
        if let Some((prev_t, prev_line)) = self.last {
            if t <= prev_t || t.is_nan() {
                self.disorder += 1;
                if self.first_disorder.is_none() {
                    self.first_disorder = Some((line, t, prev_line, prev_t));
                }
                let (kind, verb) = if t == prev_t { ("duplicate time", "repeats") } else { ("time going backwards", "goes back from") };
                skips.add(line, kind, format!("time {verb} {} s (line {prev_line}) to {} s", num(prev_t), num(t)));
                return false;
            }
            let step = t - prev_t;
            if self.max_step.is_none_or(|(m, _)| step > m) {
                self.max_step = Some((step, line));
            }
        }
        self.last = Some((t, line));
        true
    }
}

/// Stage 8, the rows: takes the sniffed text and what to read; reads every data row and returns
/// the accepted rows' times (s) and raw values, the skipped rows counted, and the largest time
/// step. Errors: [`ImportError::NotText`] (the reader fails), [`ImportError::NotANumber`],
/// [`ImportError::TimeNotIncreasing`] (more than max(2, 1 %) rows out of order),
/// [`ImportError::NoData`] (no rows) and [`ImportError::TooFewRows`] (under two accepted).
pub(super) fn read_rows(text: &Text<'_>, plan: &Plan<'_>) -> Result<Rows, ImportError> {
    let body = text.body.as_bytes();
    let data_line = text.layout.data_line;
    let h = text.names.len();
    let time = plan.time;
    let needed: [Option<usize>; 3] = match plan.source {
        Source::Angle(a) | Source::Omega { col: a, .. } => [time.source.column(), Some(a), None],
        Source::Track { x, y, .. } => [time.source.column(), Some(x), Some(y)],
    };
    let mut rdr = sniff::reader(body, text.delim);
    let mut rec = csv::StringRecord::new();
    let mut skips = Skips::default();
    let mut order = Order::default();
    let mut rows_read = 0usize;
    let (mut t_s, mut raw, mut raw_y) = (Vec::new(), Vec::new(), Vec::new());
    loop {
        match rdr.read_record(&mut rec) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                let line = e.position().map_or(data_line, |p| data_line + p.line() as usize);
                // Not `e.to_string()`: csv's Display links std's I/O error texts into the page's
                // wasm (0.8 KB) for a reader over bytes in memory, which has no I/O to fail.
                let detail = match e.kind() {
                    csv::ErrorKind::Utf8 { err, .. } => format!("invalid UTF-8 in field {}", err.field() + 1),
                    _ => "not readable as CSV".into(),
                };
                return Err(ImportError::NotText { line, detail });
            }
        }
        let line = rec.position().map_or(data_line, |p| {
            let blank = body.get(p.byte() as usize..).map_or(0, |b| b.iter().take_while(|&&c| c == b'\n').count());
            data_line + (p.line() as usize).saturating_sub(1) + blank
        });
        let fields = record_fields(&rec, text.delim);
        if fields.is_empty() {
            continue;
        }
        rows_read += 1;
        if plan.mark.paired && !sniff::row_pairs_ok(&fields, h) {
            skips.add(line, "ambiguous decimal comma", format!("{} fields under {h} names: cannot pair decimal commas", fields.len()));
            continue;
        }
        let row = Row { fields: &fields, paired: plan.mark.paired };
        let [tv, a, b] = match read_cells(&row, needed, plan.mark.dec_comma, line, plan.table)? {
            Cells::Values(vals) => vals,
            Cells::Skip(kind, why) => {
                skips.add(line, kind, why);
                continue;
            }
        };
        if let Some(q) = plan.quality.and_then(|j| row.get(j)).and_then(|c| match sniff::parse_cell(&c, plan.mark.dec_comma) {
            Cell::Value(v) => Some(v),
            _ => None,
        }) && q < super::TRACK_DOUBTFUL_BELOW
        {
            let name = plan.quality.map_or_else(String::new, |j| plan.table.name_of(j));
            skips.add(line, DOUBTFUL_SKIP, format!("track quality {} in column '{name}' is below {}", num(q), num(super::TRACK_DOUBTFUL_BELOW)));
            continue;
        }
        let t = match &time.source {
            TimeSource::Rate(r) => (rows_read - 1) as f64 / r.hz,
            TimeSource::Column(_) => tv * time.scale,
        };
        if !t.is_finite() {
            // A finite number of minutes can still overflow when turned into seconds.
            skips.add(line, "infinite value", format!("time {} {} in column '{}' is too large to express in seconds", num(tv), time.unit, time.name));
            continue;
        }
        if !order.accept(t, line, &mut skips) {
            continue;
        }
        t_s.push(t);
        raw.push(a);
        if let Source::Track { .. } = plan.source {
            raw_y.push(b);
        }
    }

    if order.disorder > (rows_read / 100).max(2) {
        let (line, t, prev_line, prev_t) = order.first_disorder.unwrap_or((data_line, f64::NAN, data_line, f64::NAN));
        return Err(ImportError::TimeNotIncreasing { line, column: time.name.clone(), t, prev_line, prev_t, out_of_order: order.disorder });
    }
    if t_s.len() < 2 {
        if rows_read == 0 {
            return Err(ImportError::NoData { header_lines: text.layout.preamble.len(), last_line: data_line.saturating_sub(1) });
        }
        return Err(ImportError::TooFewRows { rows: t_s.len(), rows_read, line: data_line, first_skip: skips.listed.first().cloned() });
    }
    Ok(Rows { rows_read, skips, t_s, raw, raw_y, max_step: order.max_step })
}
