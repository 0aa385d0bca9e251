//! A video's frame clock, read from the frames' own times (container presentation timestamps):
//! the frame rate, whether it varies, and frames dropped or doubled.
//!
//! A clock error is one of the effects the diagnosis names, so the tracker never makes times up
//! from an index and a nominal rate; this module says what the measured times show, for the
//! report and the page.
//!
//! Rules (Δt the gaps between successive frame times, Δ̃ their median):
//! - **dropped**: a gap Δt ≥ 1.5 Δ̃ counts round(Δt / Δ̃) − 1 frames missing;
//! - **variable frame rate**: more than 5 % of the gaps below 1.5 Δ̃ differ from Δ̃ by more than
//!   10 % (phones record at a varying rate in low light; a few jittered timestamps are not it);
//! - **doubled**: a frame whose picture repeats the previous one ([`repeats`]) while the bob is
//!   moving (its tracked positions one frame before and one after lie more than 2 px apart;
//!   [`doubled`]) — a new time but no new picture, as an encoder writes when the camera stalls.
//!   A compressed video of a still scene repeats its picture too (skipped blocks), which is not
//!   a doubled frame: hence the motion test.

/// What the frame times (and repeated pictures) show.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameClock {
    /// Frames.
    pub frames: usize,
    /// Median gap between frames, s.
    pub median_dt_s: f64,
    /// The frame rate, frames per second: (frames − 1 + dropped) / (last time − first time),
    /// so that a container's rounded times (WebM keeps whole milliseconds: gaps of 16 and 17 ms
    /// at 60 fps) still give the rate recorded.
    pub fps: f64,
    /// Shortest and longest gap, s.
    pub min_dt_s: f64,
    /// Longest gap, s.
    pub max_dt_s: f64,
    /// The frame rate varies (rule in the module doc).
    pub variable: bool,
    /// Frames missing from the gaps (rule in the module doc).
    pub dropped: usize,
    /// Frames whose picture repeats the previous frame's.
    pub doubled: usize,
}

impl FrameClock {
    /// From the frame times, s, in presentation order, and per frame whether its picture repeats
    /// the previous one (`repeated[i]`; may be empty). `Err` when fewer than two times, a time is
    /// not finite, or times do not increase (the frame named).
    pub fn from_times(times_s: &[f64], repeated: &[bool]) -> Result<FrameClock, String> {
        if times_s.len() < 2 {
            return Err(format!("{} frame time(s): a clock needs at least two", times_s.len()));
        }
        let mut dt = Vec::with_capacity(times_s.len() - 1);
        for (i, w) in times_s.windows(2).enumerate() {
            if !(w[0].is_finite() && w[1].is_finite()) {
                return Err(format!("frame {}'s time is not a finite number of seconds", if w[0].is_finite() { i + 1 } else { i }));
            }
            if w[1] <= w[0] {
                return Err(format!("frame {} at {} s is not after frame {} at {} s: frame times must increase", i + 1, w[1], i, w[0]));
            }
            dt.push(w[1] - w[0]);
        }
        let mut sorted = dt.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2];
        let mut dropped = 0;
        let (mut regular, mut off) = (0usize, 0usize);
        for &d in &dt {
            if d >= 1.5 * median {
                dropped += (d / median).round() as usize - 1;
            } else {
                regular += 1;
                if (d / median - 1.0).abs() > 0.10 {
                    off += 1;
                }
            }
        }
        Ok(FrameClock {
            frames: times_s.len(),
            median_dt_s: median,
            fps: (times_s.len() - 1 + dropped) as f64 / (times_s[times_s.len() - 1] - times_s[0]),
            min_dt_s: sorted[0],
            max_dt_s: sorted[sorted.len() - 1],
            variable: off as f64 > 0.05 * regular as f64,
            dropped,
            doubled: repeated.iter().filter(|&&r| r).count(),
        })
    }

    /// One sentence for the report and the page.
    pub fn describe(&self) -> String {
        let mut s = format!(
            "{} frames at {:.3} fps (gaps {:.3}–{:.3} ms){}",
            self.frames,
            self.fps,
            1e3 * self.min_dt_s,
            1e3 * self.max_dt_s,
            if self.variable { ", a variable frame rate" } else { ", a constant frame rate" }
        );
        match (self.dropped, self.doubled) {
            (0, 0) => s.push_str("; no frame dropped or doubled"),
            (d, 0) => s.push_str(&format!("; {d} frame(s) dropped (gaps of 1.5 frames or more)")),
            (0, r) => s.push_str(&format!("; {r} frame(s) doubled (a picture repeated under a new time)")),
            (d, r) => s.push_str(&format!("; {d} frame(s) dropped and {r} doubled")),
        }
        s
    }
}

/// Whether picture `cur` repeats `prev`: none of their 8-bit samples (every `step`-th, same
/// length and layout) differs by more than 1 grey level. A moving bob changes hundreds of
/// pixels from one frame to the next; a repeated (skipped) frame changes none.
pub fn repeats(prev: &[u8], cur: &[u8], step: usize) -> bool {
    if prev.len() != cur.len() || prev.is_empty() {
        return false;
    }
    (0..cur.len()).step_by(step.max(1)).all(|i| prev[i].abs_diff(cur[i]) <= 1)
}

/// The doubled frames (rule in the module doc): `repeated[i]` (from [`repeats`]) where the bob's
/// positions at frames i − 1 and i + 1 (`x_px`, `y_px`; NaN where lost) lie more than 2 px apart.
pub fn doubled(repeated: &[bool], x_px: &[f64], y_px: &[f64]) -> Vec<bool> {
    (0..repeated.len())
        .map(|i| repeated[i] && i >= 1 && i + 1 < x_px.len().min(y_px.len()) && (x_px[i + 1] - x_px[i - 1]).hypot(y_px[i + 1] - y_px[i - 1]) > 2.0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_rate_with_drops_and_doubles() {
        // 30 fps, frames 10 and 20–21 missing.
        let t: Vec<f64> = (0..60).filter(|i| *i != 10 && *i != 20 && *i != 21).map(|i| i as f64 / 30.0).collect();
        let mut rep = vec![false; t.len()];
        rep[5] = true;
        let c = FrameClock::from_times(&t, &rep).unwrap();
        assert!((c.fps - 30.0).abs() < 1e-9, "{c:?}");
        assert_eq!((c.dropped, c.doubled, c.variable), (3, 1, false), "{c:?}");
        assert!(c.describe().contains("3 frame(s) dropped and 1 doubled"), "{}", c.describe());
    }

    #[test]
    fn variable_rate_is_seen_and_jitter_is_not() {
        // Alternating 30 and 24 fps gaps: variable.
        let mut t = vec![0.0];
        for i in 0..100 {
            let last = *t.last().unwrap();
            t.push(last + if i % 2 == 0 { 1.0 / 30.0 } else { 1.0 / 24.0 });
        }
        assert!(FrameClock::from_times(&t, &[]).unwrap().variable);
        // 60 fps with one timestamp jittered by 20 %: constant.
        let mut t: Vec<f64> = (0..200).map(|i| i as f64 / 60.0).collect();
        t[50] += 0.2 / 60.0;
        let c = FrameClock::from_times(&t, &[]).unwrap();
        assert!(!c.variable && c.dropped == 0, "{c:?}");
    }

    #[test]
    fn rounded_times_keep_the_rate() {
        // 60 fps stored in whole milliseconds (WebM): gaps of 16 and 17 ms.
        let t: Vec<f64> = (0..361).map(|i| (i as f64 * 1000.0 / 60.0).round() / 1000.0).collect();
        let c = FrameClock::from_times(&t, &[]).unwrap();
        assert!((c.fps - 60.0).abs() < 1e-9 && !c.variable && c.dropped == 0, "{c:?}");
    }

    #[test]
    fn bad_times_are_errors() {
        assert!(FrameClock::from_times(&[0.0], &[]).unwrap_err().contains("at least two"));
        assert!(FrameClock::from_times(&[0.0, 0.1, 0.1], &[]).unwrap_err().contains("frame 2"));
        assert!(FrameClock::from_times(&[0.0, f64::NAN], &[]).unwrap_err().contains("frame 1"));
    }

    #[test]
    fn doubled_only_while_moving() {
        let rep = [false, true, false, true, false];
        let x = [0.0, 5.0, 10.0, 10.0, 10.0];
        let y = [0.0; 5];
        // Frame 1 repeats while the bob moves 10 px over frames 0–2; frame 3 repeats at rest.
        assert_eq!(doubled(&rep, &x, &y), vec![false, true, false, false, false]);
    }

    #[test]
    fn repeated_pictures() {
        let a: Vec<u8> = (0..1000).map(|i| (i * 7 % 251) as u8).collect();
        let mut b = a.clone();
        assert!(repeats(&a, &b, 4));
        for (i, v) in b.iter_mut().enumerate() {
            *v = if i % 2 == 0 { v.saturating_add(1) } else { v.saturating_sub(1) }; // ±1 level: rounding, a repeat
        }
        assert!(repeats(&a, &b, 1));
        b[500] = b[500].wrapping_add(9); // one changed pixel (stride 1 sees it; stride 7 skips it)
        assert!(!repeats(&a, &b, 1));
        assert!(repeats(&a, &b, 7));
        assert!(!repeats(&a, &b[..10], 1));
    }
}
