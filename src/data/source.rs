//! Which columns feed the record: the angle (or an (x, y) track, or an angular velocity), the time,
//! and the units they are read in, decided from the header and, where it says nothing, from the
//! content of the first rows ([`Profile`]).

use super::columns::{self, Column, Kind};
use super::rows::Profile;
use super::{AngleUnit, ImportError, ImportOptions, Table, TimeUnit, content, meta, num, thousands};

/// Which columns feed the record.
#[derive(Clone, Copy, Debug)]
pub(super) enum Source {
    Angle(usize),
    /// An (x, y) track; `pivot: None` = fitted.
    Track {
        x: usize,
        y: usize,
        pivot: Option<(f64, f64)>,
    },
    /// Angular velocity only: the column and its factor to rad/s.
    Omega {
        col: usize,
        factor: f64,
    },
}

impl Source {
    pub(super) fn columns(self) -> Vec<usize> {
        match self {
            Source::Angle(a) | Source::Omega { col: a, .. } => vec![a],
            Source::Track { x, y, .. } => vec![x, y],
        }
    }
}

/// Where the time comes from.
#[derive(Clone, Debug)]
pub(super) enum TimeSource {
    Column(usize),
    /// t = row index / rate, the rate stated above the data.
    Rate(meta::Rate),
}

impl TimeSource {
    /// The time column; `None` for a sample rate.
    pub(super) fn column(&self) -> Option<usize> {
        match self {
            TimeSource::Column(t) => Some(*t),
            TimeSource::Rate(_) => None,
        }
    }
}

/// The angle's source as chosen ([`Decider::choose_source`]).
pub(super) struct SourceChoice {
    pub(super) source: Source,
    /// Angle-column candidates, best first, when there were two or more (else empty).
    pub(super) candidates: Vec<usize>,
    /// The time, when it was decided together with the angle (from the content).
    pub(super) early_time: Option<TimeSource>,
}

/// The time as chosen ([`Decider::choose_time`]).
pub(super) struct TimeChoice {
    pub(super) source: TimeSource,
    /// The time column's name; "" for a sample rate.
    pub(super) name: String,
    /// Seconds per unit of the time column's values (1 for a sample rate).
    pub(super) scale: f64,
    /// The time unit's label ("s", "ms", …).
    pub(super) unit: &'static str,
}

/// What the choices are made from: the options, the columns and their content, and a sampling rate
/// stated above the data.
pub(super) struct Decider<'a> {
    pub(super) opts: &'a ImportOptions,
    pub(super) table: &'a Table,
    pub(super) profile: &'a Profile,
    pub(super) rate: Option<meta::Rate>,
}

impl Decider<'_> {
    fn name_of(&self, j: usize) -> String {
        self.table.name_of(j)
    }

    /// The steady step column `j` rises by (within the profile), if it does.
    fn steady(&self, j: usize) -> Option<f64> {
        self.profile.stats.get(j).and_then(|s| s.steady_step)
    }

    /// Columns the content may assign: not marked as something else by their name or unit.
    fn unmarked(&self, j: usize) -> bool {
        self.table.cols.get(j).is_some_and(|c| matches!(c.kind, Kind::Other | Kind::X | Kind::Y))
    }

    /// An angle column with no values, or one value throughout (within the profile).
    fn dead(&self, j: usize) -> Option<&'static str> {
        self.profile
            .stats
            .get(j)
            .map(|s| {
                if s.n == 0 {
                    "empty"
                } else if s.live() {
                    ""
                } else {
                    "constant"
                }
            })
            .filter(|s| !s.is_empty())
    }

    /// The angle columns named or unit-marked as such, best first: named with an angle unit, named
    /// without one, an angle unit only, encoder counts. Never `time_column`.
    fn angle_candidates(&self) -> Vec<usize> {
        let rank = |c: &Column| match c.kind {
            Kind::Angle { unit: Some(_), named: true } => Some(0),
            Kind::Angle { unit: None, named: true } => Some(1),
            Kind::Angle { .. } => Some(2),
            Kind::Counts => Some(3),
            _ => None,
        };
        let ranked: Vec<(u8, usize)> =
            self.table.cols.iter().enumerate().filter(|(j, _)| Some(*j) != self.opts.time_column).filter_map(|(j, c)| rank(c).map(|r| (r, j))).collect();
        // By rank, ties in column order (the order they were listed in).
        let keys: Vec<f64> = ranked.iter().map(|&(r, _)| f64::from(r)).collect();
        crate::order::order_by(&keys).into_iter().map(|i| ranked[i].1).collect()
    }

    /// The time, avoiding the columns in `exclude` (those of the angle): `time_column`, else a
    /// column marked as time, else a stated rate over a single data column, else the first column
    /// if it increases, else a column rising by a steady step, else a stated rate (notes say which);
    /// [`ImportError::NoTimeColumn`] when none applies.
    fn pick_time(&self, exclude: &[usize], notes: &mut Vec<String>) -> Result<TimeSource, ImportError> {
        let (opts, cols, ncols) = (self.opts, &self.table.cols, self.table.ncols());
        if let Some(t) = opts.time_column {
            return Ok(TimeSource::Column(t));
        }
        if let Some(t) = cols.iter().position(|c| matches!(c.kind, Kind::Time(_))).filter(|t| !exclude.contains(t)) {
            return Ok(TimeSource::Column(t));
        }
        if let Some(r) = self.rate.as_ref().filter(|_| self.table.data_width <= 1) {
            return Ok(TimeSource::Rate(r.clone()));
        }
        if self.profile.first_increasing && !exclude.contains(&0) && ncols > 1 {
            notes.push(format!("no column is marked as time; using the first column '{}' because it increases", self.name_of(0)));
            return Ok(TimeSource::Column(0));
        }
        if let Some((t, step)) = (0..ncols).filter(|j| !exclude.contains(j)).find_map(|j| self.steady(j).map(|s| (j, s))) {
            notes.push(format!("no column is marked as time; using '{}' because it rises by a steady step ({})", self.name_of(t), num(step)));
            return Ok(TimeSource::Column(t));
        }
        if let Some(r) = &self.rate {
            return Ok(TimeSource::Rate(r.clone()));
        }
        Err(ImportError::NoTimeColumn { columns: self.table.names.clone() })
    }

    /// The angle (or track) among `cands` as the content decides it ([`content::decide`]);
    /// [`ImportError::NoAngleColumn`] with the candidates when it does not.
    fn by_content(&self, cands: &[usize], notes: &mut Vec<String>) -> Result<Source, ImportError> {
        match content::decide(cands, &self.profile.stats, &self.profile.columns, &|j| self.name_of(j), notes) {
            content::Decision::Angle(a) => Ok(Source::Angle(a)),
            content::Decision::Track { x, y } => Ok(Source::Track { x, y, pivot: self.opts.pivot_xy }),
            content::Decision::Unclear(candidates) => Err(ImportError::NoAngleColumn { columns: self.table.names.clone(), candidates }),
        }
    }

    /// Misleading names: columns `x` and `y` are named like a track, but `t` (one of them) rises
    /// by a steady `step`. Takes `t` (or `time_column`) as the time and lets the content decide the
    /// angle among the unmarked rest; returns both, with a note.
    fn misnamed_track(&self, x: usize, y: usize, t: usize, step: f64, notes: &mut Vec<String>) -> Result<(Source, TimeSource), ImportError> {
        notes.push(format!(
            "the header names '{}' and '{}' like an (x, y) track, but '{}' rises by a steady step ({}): read as the time, the other columns decided from their content; set time_column, angle_column (--time-column, --angle-column) or give the pivot (--pivot X,Y) to override",
            self.name_of(x),
            self.name_of(y),
            self.name_of(t),
            num(step)
        ));
        let time = self.opts.time_column.unwrap_or(t);
        let cands: Vec<usize> = (0..self.table.ncols()).filter(|&j| j != time && self.unmarked(j)).collect();
        Ok((self.by_content(&cands, notes)?, TimeSource::Column(time)))
    }

    /// No names, or names that say nothing: the time as [`pick_time`](Self::pick_time) finds it,
    /// then the angle from the content of the unmarked columns left (the one column left in a file
    /// without names is the angle); returns both.
    fn content_decides(&self, notes: &mut Vec<String>) -> Result<(Source, TimeSource), ImportError> {
        let time = self.pick_time(&[], notes)?;
        let tcol = time.column();
        let cands: Vec<usize> = (0..self.table.ncols()).filter(|&j| Some(j) != tcol && self.unmarked(j)).collect();
        let source = match cands.as_slice() {
            [c] if self.table.unnamed => {
                notes.push(format!("no column names; {} taken as the angle", self.name_of(*c)));
                Source::Angle(*c)
            }
            _ => self.by_content(&cands, notes)?,
        };
        Ok((source, time))
    }

    /// Stage 5, the angle's source: takes the columns and their profile; returns where the angle
    /// comes from, the angle-column candidates, and the time if it was decided with the angle. In
    /// order: `angle_column`; a track with `pivot_xy`; x or y rising by a steady step (the time; the
    /// rest decided from the content); the best-ranked angle column, unless it is empty or constant
    /// beside an (x, y) track; that track; an angular velocity ([`omega_source`]); else the content.
    pub(super) fn choose_source(&self, notes: &mut Vec<String>) -> Result<SourceChoice, ImportError> {
        let (opts, cols) = (self.opts, &self.table.cols);
        let first_of = |k: &Kind| cols.iter().position(|c| &c.kind == k);
        let xy = match (first_of(&Kind::X), first_of(&Kind::Y)) {
            (Some(x), Some(y)) => Some((x, y)),
            _ => None,
        };
        let mut candidates = self.angle_candidates();
        let mut early_time: Option<TimeSource> = None;
        let source = if let Some(a) = opts.angle_column {
            if opts.pivot_xy.is_some() {
                notes.push("pivot_xy ignored: angle_column was given".to_owned());
            }
            Source::Angle(a)
        } else if let (Some(p), Some((x, y))) = (opts.pivot_xy, xy) {
            Source::Track { x, y, pivot: Some(p) }
        } else if let Some((x, y, t, step)) = xy.and_then(|(x, y)| self.steady(x).map(|s| (x, y, x, s)).or_else(|| self.steady(y).map(|s| (x, y, y, s)))) {
            let (source, time) = self.misnamed_track(x, y, t, step, notes)?;
            early_time = Some(time);
            candidates.clear();
            source
        } else if let Some(&a) = candidates.first().filter(|&&a| xy.is_none() || self.dead(a).is_none()) {
            Source::Angle(a)
        } else if let Some((x, y)) = xy {
            if let Some(&a) = candidates.first() {
                notes.push(format!(
                    "angle column '{}' is {}: the angle is taken from the (x, y) track '{}', '{}' instead",
                    self.name_of(a),
                    self.dead(a).unwrap_or("unusable"),
                    self.name_of(x),
                    self.name_of(y)
                ));
            }
            candidates.clear();
            Source::Track { x, y, pivot: None }
        } else if let Some(src) = omega_source(cols, &self.profile.stats, opts, notes)? {
            src
        } else {
            let (source, time) = self.content_decides(notes)?;
            early_time = Some(time);
            source
        };
        if opts.pivot_xy.is_some() && matches!(source, Source::Angle(_)) && opts.angle_column.is_none() {
            notes.push("pivot_xy ignored: no columns named x and y".to_owned());
        }
        if candidates.len() < 2 {
            candidates.clear();
        }
        Ok(SourceChoice { source, candidates, early_time })
    }

    /// Stage 6, the time: takes the angle's source and the time if it was decided with it; returns
    /// the time's source (else [`pick_time`](Self::pick_time), avoiding the angle's columns), name
    /// and unit, with notes on a stated rate and the unit. [`ImportError::SameColumn`] when the
    /// time is one of the angle's columns.
    pub(super) fn choose_time(&self, source: Source, early_time: Option<TimeSource>, notes: &mut Vec<String>) -> Result<TimeChoice, ImportError> {
        let angle_cols = source.columns();
        let time = match early_time {
            Some(t) => t,
            None => self.pick_time(&angle_cols, notes)?,
        };
        let tcol = time.column();
        if let Some(t) = tcol
            && angle_cols.contains(&t)
        {
            return Err(ImportError::SameColumn { index: t, name: self.name_of(t) });
        }
        let name = tcol.map(|t| self.name_of(t)).unwrap_or_default();
        let (scale, unit) = match &time {
            TimeSource::Rate(r) => {
                notes.push(format!("no time column: t = row index / {} Hz, from the settings' {} (line {})", num(r.hz), r.said, r.line));
                if self.opts.time_unit.is_some() {
                    notes.push("time_unit ignored: the time comes from the sample rate".to_owned());
                }
                (1.0, "s")
            }
            TimeSource::Column(t) => {
                if let Some(r) = &self.rate {
                    notes.push(format!("the settings' {} (line {}) is not used: the time comes from column '{}'", r.said, r.line, name));
                }
                self.time_unit(*t, &name, notes)?
            }
        };
        Ok(TimeChoice { source: time, name, scale, unit })
    }

    /// The unit of time column `t`, named `name`: `time_unit`, else the header's, else for
    /// whole-number stamps the one that makes the sampling plausible ([`content::integer_time_unit`]),
    /// else seconds, with a note unless the header said; returns seconds per unit and the unit's
    /// label. [`ImportError::TimeUnitUnclear`] when no unit makes whole-number stamps plausible.
    fn time_unit(&self, t: usize, name: &str, notes: &mut Vec<String>) -> Result<(f64, &'static str), ImportError> {
        let header_unit = match self.table.cols.get(t).map(|c| &c.kind) {
            Some(Kind::Time(Some((f, u)))) => Some((*f, *u)),
            _ => None,
        };
        Ok(match (self.opts.time_unit, header_unit) {
            (Some(u), h) => {
                if let Some((_, hu)) = h.filter(|(_, hu)| *hu != u.label()) {
                    notes.push(format!("time unit set to {} by the caller; the header says {hu}", u.label()));
                }
                (u.factor(), u.label())
            }
            (None, Some(h)) => h,
            (None, None) => match self.profile.stats.get(t).and_then(content::integer_time_unit) {
                Some(Ok(g)) if g.unit != TimeUnit::S => {
                    notes.push(format!(
                        "'{}' has no unit and holds whole numbers stepping by {} (median): read as {}, i.e. {} Hz over {} s (a pendulum is sampled at 1 Hz–10 kHz); set time_unit (--time-unit s|ms|us) to override",
                        name,
                        thousands(g.step as usize),
                        g.unit.label(),
                        content::sig(g.rate_hz),
                        content::sig(g.duration_s)
                    ));
                    (g.unit.factor(), g.unit.label())
                }
                Some(Err(step)) => return Err(ImportError::TimeUnitUnclear { column: name.to_owned(), step }),
                _ => {
                    notes.push(format!("no time unit for '{name}'; seconds assumed"));
                    (1.0, "s")
                }
            },
        })
    }

    /// Stage 7, the angle unit as far as it is known before reading: takes the angle's source;
    /// returns `angle_unit`, else the header's unit, else degrees for a Greek θ/φ (Tracker), and
    /// radians for a track or an angular velocity; `None` when only the values can tell. Notes
    /// overrides and an angle column that looks like a rate or a derived quantity;
    /// [`ImportError::CountsNeedUnit`] for encoder counts without `angle_unit`.
    pub(super) fn header_angle_unit(&self, source: Source, notes: &mut Vec<String>) -> Result<Option<AngleUnit>, ImportError> {
        let opts = self.opts;
        let unit = match source {
            Source::Track { .. } | Source::Omega { .. } => Some(AngleUnit::Rad),
            Source::Angle(a) => {
                let c = self.table.cols.get(a);
                let header_unit = match c.map(|c| &c.kind) {
                    Some(Kind::Angle { unit: Some(u), .. }) => Some(*u),
                    _ => None,
                };
                let is_counts = c.is_some_and(|c| c.kind == Kind::Counts);
                if is_counts && opts.angle_unit.is_none() {
                    return Err(ImportError::CountsNeedUnit { column: self.name_of(a) });
                }
                match (opts.angle_unit, header_unit) {
                    (Some(u), h) => {
                        if is_counts {
                            notes.push(format!("column '{}' holds encoder counts; read as {} as requested", self.name_of(a), u.name()));
                        } else if h.is_some_and(|h| h != u) {
                            notes.push(format!("angle unit set to {} by the caller; the header says {}", u.name(), h.map_or("", AngleUnit::name)));
                        }
                        Some(u)
                    }
                    (None, Some(u)) => Some(u),
                    (None, None) if c.is_some_and(|c| c.greek_no_unit) => {
                        notes.push(format!("'{}' has no unit; read as degrees (Tracker's default); set angle_unit to override", self.name_of(a)));
                        Some(AngleUnit::Deg)
                    }
                    (None, None) => None,
                }
            }
        };
        if let Source::Angle(a) = source
            && self.table.cols.get(a).is_some_and(|c| matches!(c.kind, Kind::AngularRate | Kind::Derived))
        {
            notes.push(format!("column '{}' does not look like a measured angle, but was chosen", self.name_of(a)));
        }
        Ok(unit)
    }
}

/// An angular-velocity-only record (phyphox's gyroscope): the axis that oscillates most (largest
/// variance about its mean, in rad/s), magnitudes (`Absolute`) and never-negative columns beside
/// signed ones left out. `Ok(None)` when there is no angular velocity column;
/// [`ImportError::AngularVelocityOnly`] when there is only a magnitude.
fn omega_source(cols: &[Column], stats: &[content::Stats], opts: &ImportOptions, notes: &mut Vec<String>) -> Result<Option<Source>, ImportError> {
    type Rate = (usize, Option<(f64, &'static str)>, bool);
    let rates: Vec<Rate> = cols
        .iter()
        .enumerate()
        .filter(|(j, _)| Some(*j) != opts.time_column)
        .filter_map(|(j, c)| columns::angular_velocity(c).map(|(f, m)| (j, f, m)))
        .collect();
    if rates.is_empty() {
        return Ok(None);
    }
    let name = |j: usize| cols.get(j).map_or_else(String::new, |c| c.name.clone());
    let magnitudes: Vec<usize> = rates.iter().filter(|r| r.2).map(|r| r.0).collect();
    let axes: Vec<(usize, Option<(f64, &'static str)>)> = rates.iter().filter(|r| !r.2).map(|r| (r.0, r.1)).collect();
    if axes.is_empty() {
        return Err(ImportError::AngularVelocityOnly { columns: magnitudes.iter().map(|&j| name(j)).collect() });
    }
    let signed = |j: usize| stats.get(j).is_some_and(|s| s.min < 0.0 && s.max > 0.0);
    let any_signed = axes.iter().any(|a| signed(a.0));
    let mut unsigned = Vec::new();
    let mut scored: Vec<(usize, f64, f64, &'static str)> = Vec::new();
    for &(j, unit) in &axes {
        if any_signed && !signed(j) {
            unsigned.push(j);
            continue;
        }
        let (factor, label) = match (unit, opts.angle_unit) {
            (Some(u), _) => u,
            (None, Some(AngleUnit::Deg)) => (std::f64::consts::PI / 180.0, "°/s"),
            (None, Some(AngleUnit::Rad)) => (1.0, "rad/s"),
            (None, None) if cols.get(j).is_some_and(|c| c.name.contains('ω')) => (std::f64::consts::PI / 180.0, "°/s"),
            (None, None) => (1.0, "rad/s"),
        };
        let var = stats.get(j).map_or(0.0, |s| (s.sd * factor).powi(2));
        scored.push((j, factor, if var.is_finite() { var } else { 0.0 }, label));
    }
    let Some(&(col, factor, var, label)) = scored.iter().max_by(|a, b| a.2.total_cmp(&b.2)) else {
        return Ok(None);
    };
    let others: Vec<String> = scored.iter().filter(|s| s.0 != col).map(|s| format!("'{}' {}", name(s.0), content::sig(s.2))).collect();
    let mut n = format!(
        "angular velocity only, no angle: '{}' (read in {label}) used, the axis that oscillates most: variance about its mean {} (rad/s)²",
        name(col),
        content::sig(var)
    );
    if !others.is_empty() {
        n.push_str(&format!(" against {}", others.join(", ")));
    }
    if !magnitudes.is_empty() {
        n.push_str(&format!(
            "; {} not considered (a magnitude, never negative)",
            magnitudes.iter().map(|&j| format!("'{}'", name(j))).collect::<Vec<_>>().join(", ")
        ));
    }
    if !unsigned.is_empty() {
        n.push_str(&format!("; {} not considered (never changes sign)", unsigned.iter().map(|&j| format!("'{}'", name(j))).collect::<Vec<_>>().join(", ")));
    }
    n.push_str("; the angle is left empty (not integrated: the start angle is unknown and an integral drifts); set angle_column (--angle-column) to choose another axis");
    notes.push(n);
    Ok(Some(Source::Omega { col, factor }))
}
