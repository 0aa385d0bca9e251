//! Normalised cross-correlation of a small template over a search window, with summed-area
//! tables for the window sums and a parabolic sub-pixel peak.
//!
//! Hand-written rather than taken from a crate (e.g. `imageproc`'s template matching): the search
//! here is a few thousand offsets around a predicted position, not a whole image; `imageproc`
//! brings `image`, `rayon` and `nalgebra` into a core that also compiles to wasm32, and computes
//! its scores over the full image. The kernel below is ~100 lines, allocation-free per frame
//! (buffers are reused) and vectorises.
//!
//! # The score
//! For a template T of n = s × s pixels with mean T̄ and zero-mean values t′ᵢ = Tᵢ − T̄, and the
//! image patch Iᵢ(u, v) under it at offset (u, v):
//!
//! ```text
//!             Σᵢ (Iᵢ − Ī)(Tᵢ − T̄)                 Σᵢ Iᵢ t′ᵢ
//! NCC(u,v) = ───────────────────────── = ──────────────────────────────────
//!            √(Σᵢ (Iᵢ − Ī)²) · √(Σᵢ t′ᵢ²)   √(S₂ − S₁²/n) · ‖t′‖
//! ```
//!
//! with the sums over the template's disc (n pixels): S₁ = Σ Iᵢ and S₂ = Σ Iᵢ², each read from
//! row-wise summed-area tables (prefix sums, two look-ups per template row: the disc is a run of
//! columns in each row); ‖t′‖ is computed once per template. The numerator is the one
//! multiply-add per disc pixel and offset. NCC is in −1..1, 1 for a patch that is an affine
//! copy (gain and offset) of the template: it ignores lighting flicker and auto-exposure.
//!
//! # Sub-pixel peak
//! Through the scores s₋, s₀, s₊ at the integer peak and its two neighbours along x (then y), the
//! parabola's vertex is at
//!
//! ```text
//! δ = (s₋ − s₊) / (2 (s₋ − 2 s₀ + s₊)),   clamped to [−½, ½],
//! ```
//!
//! and the position is the integer peak + δ, separately in x and y. By default the vertex of the
//! least-squares quadratic s ≈ a + bx + cy + dx² + exy + fy² through the 5 × 5 scores about the
//! peak replaces it ([`quadratic_vertex`]): it uses 25 scores instead of 3 and follows a peak
//! whose axes are not x and y (a bob blurred along a slanted path).

/// A template ready for matching: a disc of radius `half` px (the bob and a thin ring of what is
/// around it), its zero-mean values and their norm. Only the disc is compared: the square's
/// corners would hold the first frame's background, which the bob leaves behind as it swings, and
/// which pulls the match toward look-alike background once motion blur has lowered the bob's
/// contrast.
#[derive(Clone, Debug)]
pub(crate) struct Template {
    /// Radius of the disc, px: the template covers centre ± half, side = 2·half + 1 pixels.
    pub half: usize,
    /// Per row of the square, the disc's columns: (first column, count).
    pub runs: Vec<(usize, usize)>,
    /// Zero-mean values t′ inside the disc (0 outside), row-major, side × side.
    pub zm: Vec<f32>,
    /// ‖t′‖ = √(Σ t′²).
    pub norm: f64,
    /// Pixels in the disc.
    pub n: usize,
    /// The template's own peak sharpness: 1 − the mean correlation of its zero-mean values with
    /// themselves shifted by one pixel left, right, up and down (Σ t′(p) t′(p + d) / ‖t′‖²). A
    /// small sharp bob's is ~0.1; a large smooth disc's falls as 1/radius (its edge is a smaller
    /// part of it). What a match's [`Peak::drop`] is judged against.
    pub self_drop: f64,
}

/// The disc's runs: row j (y = j − half) spans |x| ≤ √(half² + half − y²) (the disc of radius
/// half + ½ about the centre pixel, so that half = 1 is a plus sign, not a point).
pub(crate) fn disc_runs(half: usize) -> Vec<(usize, usize)> {
    let h = half as f64;
    (0..2 * half + 1)
        .map(|j| {
            let y = j as f64 - h;
            let r = (h * h + h - y * y).max(0.0).sqrt().floor() as usize;
            (half - r.min(half), 2 * r.min(half) + 1)
        })
        .collect()
}

impl Template {
    /// Side in pixels.
    pub fn side(&self) -> usize {
        2 * self.half + 1
    }

    /// From raw values (side × side, row-major; only the disc is used); `None` when the disc is
    /// flat (nothing to match).
    pub fn from_values(vals: &[f32], half: usize) -> Option<Template> {
        let side = 2 * half + 1;
        let runs = disc_runs(half);
        let n: usize = runs.iter().map(|r| r.1).sum();
        let mut sum = 0.0f64;
        for (j, &(a, len)) in runs.iter().enumerate() {
            sum += vals[j * side + a..j * side + a + len].iter().map(|&v| v as f64).sum::<f64>();
        }
        let mean = sum / n as f64;
        let mut zm = vec![0.0f32; side * side];
        let mut ss = 0.0f64;
        for (j, &(a, len)) in runs.iter().enumerate() {
            for i in a..a + len {
                let d = vals[j * side + i] as f64 - mean;
                zm[j * side + i] = d as f32;
                ss += d * d;
            }
        }
        let norm = ss.sqrt();
        // Less than 0.5 grey levels RMS of structure: a flat patch.
        if !(norm > 0.5 * (n as f64).sqrt()) {
            return None;
        }
        let at =
            |i: i64, j: i64| -> f64 { if i < 0 || j < 0 || i >= side as i64 || j >= side as i64 { 0.0 } else { zm[j as usize * side + i as usize] as f64 } };
        let mut shifted = 0.0f64;
        for j in 0..side as i64 {
            for i in 0..side as i64 {
                let v = at(i, j);
                if v != 0.0 {
                    shifted += v * (at(i + 1, j) + at(i - 1, j) + at(i, j + 1) + at(i, j - 1));
                }
            }
        }
        let self_drop = 1.0 - shifted / (4.0 * ss);
        Some(Template { half, runs, zm, norm, n, self_drop })
    }
}

/// The best match of one search.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Peak {
    /// Sub-pixel position of the template centre, image pixels (origin top left, y down).
    pub x_px: f64,
    /// See `x_px`.
    pub y_px: f64,
    /// NCC at the integer peak, −1..1.
    pub ncc: f64,
    /// The integer peak lies on the border of the search window (the true peak may lie outside).
    pub on_edge: bool,
    /// NCC at the peak minus the mean NCC of its four neighbours (how sharp the peak is).
    pub drop: f64,
}

/// Buffers reused from one search to the next (no allocation per frame once grown).
#[derive(Default, Debug)]
pub(crate) struct Scratch {
    region: Vec<f32>,
    pre1: Vec<f64>,
    pre2: Vec<f64>,
    score: Vec<f32>,
    acc: Vec<f32>,
}

/// A grey view of a frame: luminance of pixel (x, y).
pub(crate) trait Luma {
    fn width(&self) -> usize;
    fn height(&self) -> usize;
    /// Luminance of row `y`, columns x0..x1, written into `out` (len x1 − x0).
    fn row(&self, y: usize, x0: usize, x1: usize, out: &mut [f32]);
    /// Whether columns x0..x1 of rows y0..y1 can be read (a crop holds only part of a frame).
    fn covers(&self, _x0: usize, _y0: usize, _x1: usize, _y1: usize) -> bool {
        true
    }
}

/// A part of a frame's luminance, kept to be read again later (frame coordinates).
#[derive(Clone, Debug)]
pub(crate) struct Crop {
    /// Left column, top row of the part, in the frame.
    pub x0: usize,
    /// See `x0`.
    pub y0: usize,
    /// Size of the part, px.
    pub w: usize,
    /// See `w`.
    pub h: usize,
    /// The frame's size, px.
    pub full: (usize, usize),
    /// Luminance, row-major, w × h.
    pub data: Vec<f32>,
}

impl Crop {
    /// The part ±`reach` px about `c`, clipped to the frame.
    pub fn of<L: Luma>(img: &L, c: (f64, f64), reach: f64) -> Crop {
        let clip = |v: f64, n: usize| v.clamp(0.0, n as f64) as usize;
        let (x0, y0) = (clip(c.0 - reach, img.width()), clip(c.1 - reach, img.height()));
        let (x1, y1) = (clip(c.0 + reach + 1.0, img.width()), clip(c.1 + reach + 1.0, img.height()));
        let (w, h) = (x1 - x0, y1 - y0);
        let mut data = vec![0.0f32; w * h];
        for j in 0..h {
            img.row(y0 + j, x0, x1, &mut data[j * w..(j + 1) * w]);
        }
        Crop { x0, y0, w, h, full: (img.width(), img.height()), data }
    }
}

impl Luma for Crop {
    fn width(&self) -> usize {
        self.full.0
    }
    fn height(&self) -> usize {
        self.full.1
    }
    fn row(&self, y: usize, x0: usize, x1: usize, out: &mut [f32]) {
        let start = (y - self.y0) * self.w + x0 - self.x0;
        out.copy_from_slice(&self.data[start..start + (x1 - x0)]);
    }
    fn covers(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> bool {
        x0 >= self.x0 && y0 >= self.y0 && x1 <= self.x0 + self.w && y1 <= self.y0 + self.h
    }
}

/// Parabola vertex offset through (−1, a), (0, b), (1, c), clamped to [−½, ½].
#[inline]
pub(crate) fn parabola_offset(a: f64, b: f64, c: f64) -> f64 {
    let den = a - 2.0 * b + c;
    if !(den < 0.0) {
        return 0.0;
    }
    (0.5 * (a - c) / den).clamp(-0.5, 0.5)
}

/// Vertex of the least-squares quadratic s ≈ a + b x + c y + d x² + e x y + f y² through the
/// scores on the (2k + 1)² grid about the integer peak (x, y in −k..k): the point where the
/// gradient vanishes, [2d e; e 2f]·(x, y) = −(b, c). `None` unless the quadratic has a maximum
/// within ±k/2 (then the 1-D parabolas stand).
///
/// On a symmetric grid the normal equations split: b = Σxs/Σx², c = Σys/Σy², e = Σxys/Σx²y²,
/// and (a, d, f) from a 3 × 3 system.
pub(crate) fn quadratic_vertex(score: impl Fn(i64, i64) -> f64, k: i64) -> Option<(f64, f64)> {
    let (mut sx, mut sy, mut sxy, mut s1, mut sxx, mut syy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut m2, mut m4, mut m22, mut n) = (0.0, 0.0, 0.0, 0.0);
    for j in -k..=k {
        for i in -k..=k {
            let (x, y) = (i as f64, j as f64);
            let v = score(i, j);
            sx += x * v;
            sy += y * v;
            sxy += x * y * v;
            s1 += v;
            sxx += x * x * v;
            syy += y * y * v;
            m2 += x * x;
            m4 += x * x * x * x;
            m22 += x * x * y * y;
            n += 1.0;
        }
    }
    let (b, c, e) = (sx / m2, sy / m2, sxy / m22);
    // [n m2 m2; m2 m4 m22; m2 m22 m4]·(a, d, f) = (s1, sxx, syy); by symmetry d and f follow
    // from the sum and the difference of the last two rows.
    let dm = sxx - syy;
    let d_minus_f = dm / (m4 - m22);
    // With P = d + f: n a + m2 P = s1 and 2 m2 a + (m4 + m22) P = sxx + syy.
    let det = n * (m4 + m22) - 2.0 * m2 * m2;
    let d_plus_f = (n * (sxx + syy) - 2.0 * m2 * s1) / det;
    let (d, f) = (0.5 * (d_plus_f + d_minus_f), 0.5 * (d_plus_f - d_minus_f));
    let h = 4.0 * d * f - e * e;
    if !(d < 0.0 && f < 0.0 && h > 0.0) {
        return None;
    }
    let x = (-2.0 * f * b + e * c) / h;
    let y = (-2.0 * d * c + e * b) / h;
    let lim = 0.5 * k as f64;
    (x.abs() <= lim && y.abs() <= lim).then_some((x, y))
}

/// Search for `tpl` with its centre within ±`margin_px` of (`cx`, `cy`) (integer pixels, clipped
/// to where the template fits in the frame). `None` when no offset fits.
pub(crate) fn search<L: Luma>(img: &L, tpl: &Template, cx: f64, cy: f64, margin_px: usize, fit_half: usize, s: &mut Scratch) -> Option<Peak> {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let half = tpl.half as i64;
    let side = tpl.side();
    if !(cx.is_finite() && cy.is_finite()) {
        return None;
    }
    let (icx, icy) = (cx.round() as i64, cy.round() as i64);
    let m = margin_px as i64;
    // Candidate centres, clipped so that the template lies inside the frame.
    let (u0, u1) = ((icx - m).max(half), (icx + m).min(w - 1 - half));
    let (v0, v1) = ((icy - m).max(half), (icy + m).min(h - 1 - half));
    if u0 > u1 || v0 > v1 {
        return None;
    }
    let (nu, nv) = ((u1 - u0 + 1) as usize, (v1 - v0 + 1) as usize);
    // The region the candidates' templates cover.
    let (rx0, ry0) = ((u0 - half) as usize, (v0 - half) as usize);
    let (rw, rh) = (nu + side - 1, nv + side - 1);
    s.region.resize(rw * rh, 0.0);
    for j in 0..rh {
        img.row(ry0 + j, rx0, rx0 + rw, &mut s.region[j * rw..(j + 1) * rw]);
    }
    // Row-wise summed-area tables (prefix sums) of I and I², (rw + 1) per row: the sums of I
    // and I² over the disc at any offset are two look-ups per template row.
    let pw = rw + 1;
    s.pre1.resize(pw * rh, 0.0);
    s.pre2.resize(pw * rh, 0.0);
    for j in 0..rh {
        let (mut r1, mut r2) = (0.0f64, 0.0f64);
        s.pre1[j * pw] = 0.0;
        s.pre2[j * pw] = 0.0;
        for i in 0..rw {
            let v = s.region[j * rw + i] as f64;
            r1 += v;
            r2 += v * v;
            s.pre1[j * pw + i + 1] = r1;
            s.pre2[j * pw + i + 1] = r2;
        }
    }
    // Correlation Σ I·t′ for every candidate, row of candidates by row of template.
    s.score.resize(nu * nv, 0.0);
    s.acc.resize(nu, 0.0);
    let n = tpl.n as f64;
    for v in 0..nv {
        s.acc.fill(0.0);
        for (j, &(a, len)) in tpl.runs.iter().enumerate() {
            let row = &s.region[(v + j) * rw..(v + j + 1) * rw];
            let trow = &tpl.zm[j * side + a..j * side + a + len];
            // acc[u] += t′[j][i] · I[v + j][u + i]: contiguous in u, so it vectorises.
            for (i, &tv) in trow.iter().enumerate() {
                for (acc, &r) in s.acc.iter_mut().zip(&row[a + i..a + i + nu]) {
                    *acc += tv * r;
                }
            }
        }
        for u in 0..nu {
            let (mut s1, mut s2) = (0.0f64, 0.0f64);
            for (j, &(a, len)) in tpl.runs.iter().enumerate() {
                let base = (v + j) * pw + u + a;
                s1 += s.pre1[base + len] - s.pre1[base];
                s2 += s.pre2[base + len] - s.pre2[base];
            }
            let var = s2 - s1 * s1 / n;
            // A flat patch (less than 0.1 grey level RMS) matches nothing.
            s.score[v * nu + u] = if var > 0.01 * n { (s.acc[u] as f64 / (var.sqrt() * tpl.norm)) as f32 } else { 0.0 };
        }
    }
    let (mut best, mut bi) = (f32::NEG_INFINITY, 0usize);
    for (i, &sc) in s.score.iter().enumerate() {
        if sc > best {
            best = sc;
            bi = i;
        }
    }
    if !best.is_finite() {
        return None;
    }
    let (bu, bv) = (bi % nu, bi / nu);
    let at = |u: usize, v: usize| s.score[v * nu + u] as f64;
    let s0 = best as f64;
    let (mut dx, mut dy, mut nb, mut nsum) = (0.0, 0.0, 0usize, 0.0);
    let edge_x = bu == 0 || bu + 1 == nu;
    let edge_y = bv == 0 || bv + 1 == nv;
    if !edge_x {
        let (a, c) = (at(bu - 1, bv), at(bu + 1, bv));
        dx = parabola_offset(a, s0, c);
        nb += 2;
        nsum += a + c;
    }
    if !edge_y {
        let (a, c) = (at(bu, bv - 1), at(bu, bv + 1));
        dy = parabola_offset(a, s0, c);
        nb += 2;
        nsum += a + c;
    }
    let k = fit_half;
    if k >= 1
        && bu >= k
        && bu + k < nu
        && bv >= k
        && bv + k < nv
        && let Some((qx, qy)) = quadratic_vertex(|i, j| at((bu as i64 + i) as usize, (bv as i64 + j) as usize), k as i64)
    {
        (dx, dy) = (qx, qy);
    }
    // A border is only an edge when the window could have gone further (not the frame's border).
    let at_frame_x = (bu == 0 && u0 == half) || (bu + 1 == nu && u1 == w - 1 - half);
    let at_frame_y = (bv == 0 && v0 == half) || (bv + 1 == nv && v1 == h - 1 - half);
    let on_edge = (edge_x && !at_frame_x) || (edge_y && !at_frame_y);
    let drop = if nb > 0 { s0 - nsum / nb as f64 } else { 0.0 };
    Some(Peak { x_px: (u0 + bu as i64) as f64 + dx, y_px: (v0 + bv as i64) as f64 + dy, ncc: s0, on_edge, drop })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Img {
        w: usize,
        h: usize,
        d: Vec<f32>,
    }
    impl Luma for Img {
        fn width(&self) -> usize {
            self.w
        }
        fn height(&self) -> usize {
            self.h
        }
        fn row(&self, y: usize, x0: usize, x1: usize, out: &mut [f32]) {
            out.copy_from_slice(&self.d[y * self.w + x0..y * self.w + x1]);
        }
    }

    /// A smooth blob: its NCC peak is found to a small fraction of a pixel at a sub-pixel shift.
    fn blob(w: usize, h: usize, x: f64, y: f64) -> Img {
        let mut d = vec![0.0; w * h];
        for j in 0..h {
            for i in 0..w {
                let r2 = (i as f64 - x).powi(2) + (j as f64 - y).powi(2);
                d[j * w + i] = (40.0 + 150.0 * (-r2 / 30.0).exp() + 10.0 * ((i * 7 + j * 3) % 5) as f64 / 5.0) as f32;
            }
        }
        Img { w, h, d }
    }

    #[test]
    fn finds_a_shifted_blob_to_sub_pixel() {
        let a = blob(80, 60, 40.0, 30.0);
        let half = 8;
        let mut vals = Vec::new();
        for j in 30 - half..=30 + half {
            vals.extend_from_slice(&a.d[j * 80 + 40 - half..=j * 80 + 40 + half]);
        }
        let t = Template::from_values(&vals, half).unwrap();
        let b = blob(80, 60, 43.3, 27.6);
        let mut s = Scratch::default();
        let p = search(&b, &t, 41.0, 29.0, 6, 1, &mut s).unwrap();
        assert!((p.x_px - 43.3).abs() < 0.15 && (p.y_px - 27.6).abs() < 0.15, "{p:?}");
        assert!(p.ncc > 0.95 && !p.on_edge && p.drop > 0.0, "{p:?}");
        // Too small a window: the peak is on its edge.
        let p = search(&b, &t, 38.0, 29.0, 2, 1, &mut s).unwrap();
        assert!(p.on_edge, "{p:?}");
        // No room for the template at all.
        assert!(search(&b, &t, -100.0, 29.0, 2, 1, &mut s).is_none());
        assert!(search(&b, &t, f64::NAN, 29.0, 2, 1, &mut s).is_none());
    }

    #[test]
    fn quadratic_vertex_is_exact_for_a_quadratic() {
        let q = |x: f64, y: f64| 2.0 - 0.3 * (x - 0.4).powi(2) - 0.1 * (x - 0.4) * (y + 0.45) - 0.2 * (y + 0.45).powi(2);
        for k in 1..=3 {
            let (x, y) = quadratic_vertex(|i, j| q(i as f64, j as f64), k).unwrap();
            assert!((x - 0.4).abs() < 1e-9 && (y + 0.45).abs() < 1e-9, "k = {k}: ({x}, {y})");
        }
        // A saddle or a minimum has no peak.
        assert!(quadratic_vertex(|i, j| (i * i - j * j) as f64, 2).is_none());
        assert!(quadratic_vertex(|i, j| (i * i + j * j) as f64, 2).is_none());
    }

    #[test]
    fn flat_template_is_refused_and_parabola_is_exact_for_a_parabola() {
        assert!(Template::from_values(&[7.0; 25], 2).is_none());
        let f = |x: f64| 1.0 - (x - 0.3) * (x - 0.3);
        assert!((parabola_offset(f(-1.0), f(0.0), f(1.0)) - 0.3).abs() < 1e-12);
        assert_eq!(parabola_offset(1.0, 1.0, 1.0), 0.0);
    }
}
