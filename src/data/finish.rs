//! Finishing the measurement from the rows read: the angle unit from the values when the header
//! did not say, the record in SI units (a track's angle about its pivot, given or fitted), the
//! closing notes on the record, and the report's dialect line.

use super::rows::Rows;
use super::source::{Source, TimeChoice, TimeSource};
use super::{AngleUnit, CircleFit, ImportError, ImportOptions, Mark, Table, Text, content, decode, excerpt, num, plural};

/// Stage 9, the angle unit: takes the unit known before reading (`None`: the values decide) and
/// the rows; returns it, or, from the values, degrees if some |value| exceeds 3.3 (beyond π,
/// impossible in radians for a swinging pendulum) and radians otherwise, with a note.
pub(super) fn angle_unit(known: Option<AngleUnit>, source: Source, rows: &Rows, table: &Table, notes: &mut Vec<String>) -> AngleUnit {
    if let Some(unit) = known {
        return unit;
    }
    let max = rows.raw.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let name = match source {
        Source::Angle(a) => table.name_of(a),
        _ => String::new(),
    };
    if max > 3.3 {
        notes.push(format!("'{name}' has no unit; values reach {}, beyond π, so read as degrees; set angle_unit to override", num(max)));
        AngleUnit::Deg
    } else {
        notes.push(format!("'{name}' has no unit; values stay within ±{}, so read as radians; set angle_unit if they are degrees", num(max)));
        AngleUnit::Rad
    }
}

/// The record in SI units, and how a track's angle was found.
pub(super) struct Record {
    pub(super) phi_rad: Vec<f64>,
    pub(super) omega_rad_s: Vec<f64>,
    /// The pivot of an (x, y) track, in the track's units.
    pub(super) pivot: Option<(f64, f64)>,
    /// The circle fitted to a track given without a pivot.
    pub(super) circle: Option<CircleFit>,
}

/// Stage 10, the record: takes the source, the rows and the angle unit; returns φ in radians (an
/// angle column converted, or a track's angle about its pivot) or ω in rad/s. Notes how a
/// track's angle was computed, and `angle_unit` ignored for a track; [`ImportError::PivotNeeded`]
/// when a track's pivot cannot be found from it.
pub(super) fn record(
    source: Source,
    rows: &Rows,
    unit: AngleUnit,
    table: &Table,
    opts: &ImportOptions,
    notes: &mut Vec<String>,
) -> Result<Record, ImportError> {
    let record = match source {
        Source::Angle(_) => Record { phi_rad: rows.raw.iter().map(|&v| unit.to_rad(v)).collect(), omega_rad_s: Vec::new(), pivot: None, circle: None },
        Source::Omega { factor, .. } => Record { phi_rad: Vec::new(), omega_rad_s: rows.raw.iter().map(|&v| v * factor).collect(), pivot: None, circle: None },
        Source::Track { x, y, pivot: Some(pivot) } => track_about(x, y, pivot, rows, table, notes),
        Source::Track { x, y, pivot: None } => fitted_track(x, y, rows, table, notes)?,
    };
    if matches!(source, Source::Track { .. }) && opts.angle_unit.is_some() {
        notes.push("angle_unit ignored for an (x, y) track".to_owned());
    }
    Ok(record)
}

/// The angle of the track in columns `x`, `y` about the given pivot: φ = atan2(x − px, −(y − py)),
/// y axis up; a note says so, and warns when most points lie above the pivot.
fn track_about(x: usize, y: usize, (px, py): (f64, f64), rows: &Rows, table: &Table, notes: &mut Vec<String>) -> Record {
    notes.push(format!(
        "angle computed from the (x, y) track '{}', '{}' about pivot ({}, {}): φ = atan2(x − px, −(y − py)), positive toward +x, y axis up",
        table.name_of(x),
        table.name_of(y),
        num(px),
        num(py)
    ));
    let above = rows.raw_y.iter().filter(|&&b| b > py).count();
    if above * 2 > rows.t_s.len() {
        notes.push("most points lie above the pivot: if the y axis points down (image coordinates), negate y; the angle is otherwise off by π".to_owned());
    }
    let phi_rad = rows.raw.iter().zip(&rows.raw_y).map(|(&a, &b)| (a - px).atan2(-(b - py))).collect();
    Record { phi_rad, omega_rad_s: Vec::new(), pivot: Some((px, py)), circle: None }
}

/// The angle of the track in columns `x`, `y` about the centre of the circle fitted to it (y axis
/// down when the points lie below that centre only in image coordinates); a note gives the fit.
/// [`ImportError::PivotNeeded`] when the fit fails or is not good enough ([`CircleFit::judge`]).
fn fitted_track(x: usize, y: usize, rows: &Rows, table: &Table, notes: &mut Vec<String>) -> Result<Record, ImportError> {
    let fail = |why: String| ImportError::PivotNeeded { x: table.name_of(x), y: table.name_of(y), why };
    let f = content::fit_circle(&rows.raw, &rows.raw_y).map_err(fail)?;
    f.judge().map_err(fail)?;
    let (px, py) = f.centre;
    let (formula, sign) = if f.y_down {
        ("φ = atan2(x − px, y − py): the points lie below the pivot only if the y axis points down (image coordinates)", 1.0)
    } else {
        ("φ = atan2(x − px, −(y − py)), y axis up", -1.0)
    };
    notes.push(format!(
        "no pivot given: found by fitting the circle the track '{}', '{}' moves on (Kåsa, then Gauss–Newton on the distances): pivot ({}, {}) ± {}, radius {} with scatter {} RMS ({} % of the radius) over {} points spanning {:.1}°; {formula}, positive toward +x; give pivot_xy (--pivot X,Y) to override",
        table.name_of(x),
        table.name_of(y),
        content::sig(px),
        content::sig(py),
        content::sig(f.centre_se),
        content::sig(f.radius),
        content::sig(f.rms),
        content::sig(100.0 * f.rms / f.radius),
        f.points,
        f.span_deg
    ));
    let phi_rad = rows.raw.iter().zip(&rows.raw_y).map(|(&a, &b)| (a - px).atan2(sign * (b - py))).collect();
    Ok(Record { phi_rad, omega_rad_s: Vec::new(), pivot: Some(f.centre), circle: Some(f) })
}

/// Stage 11, the closing notes: takes the sniffed text, the time and the rows; notes the duration
/// of a record timed by a stated rate against a stated duration, a time that does not start at
/// zero, uneven time steps, and the lines skipped above the column names.
pub(super) fn closing_notes(text: &Text<'_>, time: &TimeChoice, rows: &Rows, notes: &mut Vec<String>) {
    let (rows_read, t_s) = (rows.rows_read, &rows.t_s);
    if let (TimeSource::Rate(r), Some((d, said))) = (&time.source, text.meta.duration_s()) {
        let span = rows_read as f64 / r.hz;
        let verdict = if (span - d).abs() <= 0.01 * d + 1.5 / r.hz { "as the settings' " } else { "but the settings say " };
        notes.push(format!("{} at {} Hz last {} s, {verdict}{said}", plural(rows_read, "row", "rows"), num(r.hz), num(span), said = said));
    }
    if let Some(&t0) = t_s.first()
        && t0 != 0.0
    {
        notes.push(format!("time starts at {} s; kept as recorded (not shifted to zero)", num(t0)));
    }
    if let (Some((big, big_line)), true) = (rows.max_step, t_s.len() >= 3) {
        let mut steps: Vec<f64> = t_s
            .windows(2)
            .map(|w| match w {
                [a, b] => b - a,
                _ => 0.0,
            })
            .collect();
        let mid = steps.len() / 2;
        let median = crate::order::kth(&mut steps, mid);
        if big > 1.5 * median {
            notes.push(format!(
                "uneven time steps: median {} s, largest {} s before line {big_line} (dropped frames or a paused clock?)",
                num(median),
                num(big)
            ));
        }
    }
    let (preamble, meta) = (&text.layout.preamble, &text.meta);
    let skipped_above = preamble.iter().rev().skip(text.header.used).filter(|(ln, _)| !meta.lines.contains(ln)).count();
    if let Some(&(ln, first)) = preamble.iter().find(|(ln, _)| !meta.lines.contains(ln))
        && skipped_above > 0
    {
        notes.push(format!("{} above the column names skipped, first: line {ln} '{}'", plural(skipped_above, "line", "lines"), excerpt(first, 40)));
    }
}

/// The report's dialect line: takes the sniffed text, its decimal mark and the decoding; returns
/// e.g. "semicolon-delimited, decimal comma, UTF-8 with BOM, CRLF line ends, 1 header line".
pub(super) fn dialect(text: &Text<'_>, mark: Mark, decoded: &decode::Decoded) -> String {
    let mark = match (mark.paired, mark.dec_comma) {
        (true, _) => "decimal comma (the comma also delimits: fields re-paired)",
        (false, true) => "decimal comma",
        (false, false) => "decimal point",
    };
    let mut dialect = vec![text.delim.describe().to_owned(), mark.to_owned()];
    if decoded.encoding != "UTF-8" {
        dialect.push(decoded.encoding.to_owned());
    }
    if !decoded.line_ends.is_empty() {
        dialect.push(decoded.line_ends.to_owned());
    }
    let preamble = &text.layout.preamble;
    dialect.push(if preamble.is_empty() { "no header".to_owned() } else { plural(preamble.len(), "header line", "header lines") });
    dialect.join(", ")
}
