//! The video tracker against synthetic swings with a known truth (issue 15, "Proof"): φ(t) within
//! 0.1° RMS at 720p, frame times exact, the pivot fitted to a few px, a hand over the bob marked
//! lost rather than guessed, flicker and noise, the CLI end to end on PNG frames, and bad input
//! refused with a message.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use pendulum::track::render::{Occluder, Render, Scene};
use pendulum::track::{Frame, Track, TrackOptions, Tracker, track_frames};

const BIN: &str = env!("CARGO_BIN_EXE_pendulum");

/// Render every frame and track it, streaming (one frame held at a time).
fn track_scene(sc: &Scene, pivot: Option<(f64, f64)>) -> (Render, Track) {
    let r = Render::new(sc).expect("scene renders");
    let mut buf = Vec::new();
    r.frame(0, &mut buf);
    let f = Frame::new(sc.width_px, sc.height_px, 1, &buf).unwrap();
    // The click: the bob's centre, rounded as a user's click would be, and a pixel off.
    let click = (r.bob_px[0].0.round() + 1.0, r.bob_px[0].1.round() - 1.0);
    let mut t = Tracker::new(&f, r.times_s[0], click, &TrackOptions::default()).expect("tracker starts");
    for i in 1..r.frames() {
        r.frame(i, &mut buf);
        let f = Frame::new(sc.width_px, sc.height_px, 1, &buf).unwrap();
        t.push(&f, r.times_s[i]).expect("frame tracked");
    }
    let tr = t.finish(pivot).expect("track finished");
    (r, tr)
}

/// RMS and worst |φ_tracked − φ_truth| over the frames not lost, degrees.
fn phi_error(r: &Render, tr: &Track) -> (f64, f64, usize) {
    let errs: Vec<f64> = tr.phi_deg.iter().zip(&r.phi_image_deg).filter(|(p, _)| p.is_finite()).map(|(p, t)| p - t).collect();
    let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    let worst = errs.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    (rms, worst, errs.len())
}

fn report(name: &str, r: &Render, tr: &Track) -> (f64, f64) {
    let (rms, worst, n) = phi_error(r, tr);
    let (px, py) = tr.pivot_px;
    let (tx, ty) = r.scene.pivot_px;
    let min_q = tr.points.iter().map(|p| p.quality).fold(1.0f64, f64::min);
    eprintln!(
        "{name}: {n}/{} frames tracked, φ error {rms:.4}° RMS, {worst:.4}° worst; pivot ({px:.2}, {py:.2}) vs ({tx:.2}, {ty:.2}), radius {:.2} px vs {:.2}; lowest quality {min_q:.3}; template {} px",
        tr.points.len(),
        tr.radius_px,
        r.scene.length_px,
        tr.template_px
    );
    (rms, (px - tx).hypot(py - ty))
}

/// 720p, 4 s at 60 fps, blur over the 1/60 s shutter and mild noise: within 0.1° RMS, times
/// exact, no frame lost, the pivot within 2 px.
#[test]
fn tracks_a_720p_swing_within_a_tenth_of_a_degree() {
    let sc = Scene::new(1280, 720, 60.0, 4.0, 1);
    let (r, tr) = track_scene(&sc, None);
    let (rms, pivot_err) = report("720p", &r, &tr);
    assert_eq!(tr.points.len(), 240);
    for (p, t) in tr.points.iter().zip(&r.times_s) {
        assert_eq!(p.t_s, *t, "frame times are passed through exactly");
    }
    assert_eq!(tr.lost_frames(), 0);
    assert!(tr.pivot_fitted);
    // The target is 0.1°; the tracker does 0.011° here (docs/track.md): 0.05 catches a
    // regression long before the target is missed.
    assert!(rms < 0.05, "φ error {rms}° RMS");
    assert!(pivot_err < 2.0, "pivot off by {pivot_err} px");
    assert!((tr.radius_px - sc.length_px).abs() < 2.0);
    // The same with the pivot given: the same accuracy.
    let (r, tr) = track_scene(&sc, Some(sc.pivot_px));
    let (rms, _) = report("720p, pivot given", &r, &tr);
    assert!(!tr.pivot_fitted && rms < 0.1, "φ error {rms}° RMS");
}

/// Flicker (3 % gain RMS per frame), strong sensor noise (6 grey levels RMS) and a camera tilted
/// by 2°: still within 0.1° of the image angle φ + tilt.
#[test]
fn flicker_noise_and_tilt() {
    let mut sc = Scene::new(1280, 720, 60.0, 3.0, 7);
    sc.flicker = 0.03;
    sc.noise_grey = 6.0;
    sc.tilt_deg = 2.0;
    let (r, tr) = track_scene(&sc, None);
    let (rms, pivot_err) = report("720p flicker + noise + tilt", &r, &tr);
    assert_eq!(tr.lost_frames(), 0);
    assert!(rms < 0.1, "φ error {rms}° RMS");
    assert!(pivot_err < 3.0, "pivot off by {pivot_err} px");
}

/// A phone's auto-exposure: the picture brightens by 40 % over 4 s (a cloud passing, the camera
/// adapting), and separately darkens by 30 %. NCC ignores gain; the background model estimates
/// each frame's gain, so the coverage centroid holds.
#[test]
fn auto_exposure_drift() {
    for (drift, name) in [(0.10, "720p exposure +10 %/s"), (-0.075, "720p exposure −7.5 %/s")] {
        let mut sc = Scene::new(1280, 720, 60.0, 4.0, 2);
        sc.exposure_drift_per_s = drift;
        let (r, tr) = track_scene(&sc, None);
        let (rms, pivot_err) = report(name, &r, &tr);
        assert_eq!(tr.lost_frames(), 0, "{name}");
        assert!(rms < 0.1, "{name}: φ error {rms}° RMS");
        assert!(pivot_err < 3.0, "{name}: pivot off by {pivot_err} px");
    }
}

/// A phone held in the hand: the whole picture shakes by 2 px RMS per axis (whole pixels, up to
/// ~6 px). Stabilised (the default), the track stays within 0.1° RMS of the truth and the shift
/// undone is the camera's; without it, φ about a fixed pivot errs by the shake over the
/// pendulum's length (asserted worse), which is what stabilisation is for.
#[test]
fn a_shaking_camera_is_followed() {
    let mut sc = Scene::new(1280, 720, 60.0, 3.0, 1);
    sc.shake_px = 2.0;
    let (r, tr) = track_scene(&sc, None);
    let (rms, _) = report("720p camera shake 2 px RMS, stabilised", &r, &tr);
    let max_cam = r.camera_px.iter().map(|&(x, y)| (x as f64).hypot(y as f64)).fold(0.0, f64::max);
    eprintln!("camera moved up to {max_cam:.1} px; undone up to {:.1} px", tr.max_camera_shift_px());
    assert!(max_cam >= 3.0, "the scene shakes: {max_cam} px");
    assert_eq!(tr.lost_frames(), 0);
    assert!(rms < 0.1, "stabilised: φ error {rms}° RMS");
    let c0 = r.camera_px[0];
    let wrong = r.camera_px.iter().zip(&tr.camera_shift_px).filter(|(c, s)| (c.0 - c0.0, c.1 - c0.1) != **s).count();
    assert!(wrong <= r.frames() / 50, "the shift undone is the camera's in all but {wrong} of {} frames", r.frames());
    let opts = TrackOptions { stabilise: false, ..TrackOptions::default() };
    let mut buf = Vec::new();
    r.frame(0, &mut buf);
    let f = Frame::new(sc.width_px, sc.height_px, 1, &buf).unwrap();
    let (bx, by) = (r.bob_px[0].0 + c0.0 as f64, r.bob_px[0].1 + c0.1 as f64);
    let mut t = Tracker::new(&f, r.times_s[0], (bx.round(), by.round()), &opts).unwrap();
    for i in 1..r.frames() {
        r.frame(i, &mut buf);
        t.push(&Frame::new(sc.width_px, sc.height_px, 1, &buf).unwrap(), r.times_s[i]).unwrap();
    }
    let (rms_off, _) = report("720p camera shake 2 px RMS, not stabilised", &r, &t.finish(None).unwrap());
    assert!(rms_off > 2.0 * rms, "stabilisation matters here: {rms_off}° without, {rms}° with");
}

/// A hand passes over the bob for ~0.2 s: the frames where it covers most of the bob are lost or
/// of low quality, never a confident wrong position; the track is taken again after it.
#[test]
fn a_hand_over_the_bob_is_marked_not_guessed() {
    let mut sc = Scene::new(1280, 720, 60.0, 3.0, 11);
    sc.occluder = Some(Occluder { t_start_s: 1.2, t_end_s: 1.45, radii_px: (40.0, 70.0), grey: 175.0 });
    let (r, tr) = track_scene(&sc, None);
    let (rms, _) = report("720p with a hand", &r, &tr);
    let covered: Vec<usize> = (0..r.frames()).filter(|&i| r.occluded[i] > 0.5).collect();
    assert!(covered.len() >= 4, "the hand covers the bob in {} frames", covered.len());
    for &i in &covered {
        let p = tr.points[i];
        assert!(p.quality < 0.5, "frame {i}: {:.0} % covered, quality {:.3}", 100.0 * r.occluded[i], p.quality);
    }
    let lost = tr.lost_frames();
    assert!(lost >= covered.len() / 2, "{lost} frames lost, {} covered", covered.len());
    // Every frame kept with quality ≥ 0.5 is right.
    for (i, (p, phi)) in tr.points.iter().zip(&tr.phi_deg).enumerate() {
        if p.quality >= 0.5 {
            let e = (phi - r.phi_image_deg[i]).abs();
            assert!(e < 0.3, "frame {i}: quality {:.3} but φ off by {e:.3}°", p.quality);
        }
    }
    // Taken again: the last second is all tracked.
    assert!(tr.points[r.frames() - 60..].iter().all(|p| p.quality >= 0.5));
    assert!(rms < 0.15, "φ error {rms}° RMS over the frames kept");
}

/// A hand over the bob while it is held at its release angle (the page's e2e case, natively):
/// the track's lost and doubtful rows are skipped at import (its `quality` column), so the hold
/// reads as a hold and the release is found where the hand let go, t = 0.
#[test]
fn a_hand_before_the_release_does_not_hide_it() {
    let mut sc = Scene::new(1280, 720, 60.0, 3.2, 6);
    sc.t_first_s = -1.2;
    sc.occluder = Some(Occluder { t_start_s: -0.9, t_end_s: -0.5, radii_px: (40.0, 70.0), grey: 175.0 });
    let (r, tr) = track_scene(&sc, None);
    let covered = (0..r.frames()).filter(|&i| r.occluded[i] > 0.5).count();
    assert!(covered >= 3, "the hand covers the bob in {covered} frames");
    let csv = tr.to_csv();
    let m = pendulum::data::import_csv(csv.as_bytes(), &Default::default()).expect("the track imports");
    let skipped = m.report.rows_skipped;
    assert!(skipped >= covered, "{skipped} rows skipped, {covered} frames covered: {}", m.report.summary());
    assert_eq!(skipped, tr.lost_frames() + tr.doubtful_frames(), "{}", m.report.summary());
    let sigma = 0.05f64.to_radians();
    let rel = pendulum::fit::find_release(&m.t_s, &m.phi_rad, sigma).expect("a release");
    let at = m.t_s[rel.index];
    eprintln!("hand before release: {}; released at {at:.4} s ({:?})", m.report.summary(), rel.why);
    assert!(at.abs() <= 2.5 / 60.0, "released at {at} s; the hand let go at 0 s");
    // The same track without its quality column keeps the doubtful rows (printed: whether they
    // break the hold depends on how far off they are).
    let bare: String = csv.lines().map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a).to_owned() + "\n").collect();
    let m2 = pendulum::data::import_csv(bare.as_bytes(), &Default::default()).expect("imports");
    let at2 = pendulum::fit::find_release(&m2.t_s, &m2.phi_rad, sigma).map(|r| m2.t_s[r.index]);
    eprintln!("without the quality column: {}; release {at2:?}", m2.report.summary());
}

/// Other backgrounds (seeds 2 and 5 were the hardest of seeds 1–7 in docs/track.md): within
/// 0.1° RMS and the pivot within 2 px.
#[test]
fn other_backgrounds() {
    for seed in [2, 5] {
        let sc = Scene::new(1280, 720, 60.0, 3.0, seed);
        let (r, tr) = track_scene(&sc, None);
        let (rms, pivot_err) = report(&format!("720p seed {seed}"), &r, &tr);
        assert_eq!(tr.lost_frames(), 0);
        assert!(rms < 0.1, "seed {seed}: φ error {rms}° RMS");
        assert!(pivot_err < 2.0, "seed {seed}: pivot off by {pivot_err} px");
    }
}

/// 1080p: the same accuracy (one swing, to keep the test short).
#[test]
fn tracks_a_1080p_swing() {
    let sc = Scene::new(1920, 1080, 60.0, 1.5, 5);
    let (r, tr) = track_scene(&sc, None);
    let (rms, pivot_err) = report("1080p", &r, &tr);
    assert_eq!(tr.lost_frames(), 0);
    assert!(rms < 0.1, "φ error {rms}° RMS");
    assert!(pivot_err < 3.0, "pivot off by {pivot_err} px");
}

/// RGB and RGBA frames track as their grey.
#[test]
fn colour_frames_track() {
    let sc = Scene::new(640, 360, 60.0, 1.5, 2);
    let r = Render::new(&sc).unwrap();
    let mut grey = Vec::new();
    let mut rgb: Vec<Vec<u8>> = Vec::new();
    for i in 0..r.frames() {
        r.frame(i, &mut grey);
        rgb.push(grey.iter().flat_map(|&g| [g, g, g, 255]).collect());
    }
    let frames: Vec<Frame> = rgb.iter().map(|d| Frame::new(640, 360, 4, d).unwrap()).collect();
    let tr = track_frames(&frames, &r.times_s, r.bob_px[0], None, &TrackOptions::default()).unwrap();
    let (rms, _) = report("360p RGBA", &r, &tr);
    assert!(rms < 0.2, "φ error {rms}° RMS");
}

/// Bad input: a message saying what is wrong, no panic.
#[test]
fn bad_input_is_refused_with_a_message() {
    let d = vec![100u8; 64 * 48];
    let f = Frame::new(64, 48, 1, &d).unwrap();
    let o = TrackOptions::default();
    let e = Tracker::new(&f, 0.0, (70.0, 10.0), &o).unwrap_err();
    assert!(e.contains("outside the 64 × 48 px frame"), "{e}");
    let e = Tracker::new(&f, 0.0, (-1.0, 10.0), &o).unwrap_err();
    assert!(e.contains("outside"), "{e}");
    let e = Tracker::new(&f, 0.0, (f64::NAN, 10.0), &o).unwrap_err();
    assert!(e.contains("outside"), "{e}");
    let e = Tracker::new(&f, 0.0, (30.0, 20.0), &o).unwrap_err();
    assert!(e.contains("flat"), "{e}");
    // A textured frame: too near the edge, sizes, times.
    let sc = Scene::new(160, 120, 60.0, 0.1, 1);
    let r = Render::new(&sc).unwrap();
    let mut b = Vec::new();
    r.frame(0, &mut b);
    let f = Frame::new(160, 120, 1, &b).unwrap();
    let e = Tracker::new(&f, 0.0, (1.0, 1.0), &TrackOptions { template_half_px: Some(8), ..o.clone() }).unwrap_err();
    assert!(e.contains("too near the edge"), "{e}");
    let mut t = Tracker::new(&f, 0.0, r.bob_px[0], &o).unwrap();
    let small = Frame::new(64, 48, 1, &d).unwrap();
    assert!(t.push(&small, 0.1).unwrap_err().contains("64 × 48 px, the first frame 160 × 120"));
    let e = t.push(&f, 0.0).unwrap_err();
    assert!(e.contains("not after frame 0"), "{e}");
    assert!(t.push(&f, f64::NAN).is_err());
    // A frame built field by field with too short a buffer.
    let bad = Frame { width: 160, height: 120, channels: 1, data: &b[..100] };
    assert!(t.push(&bad, 0.5).unwrap_err().contains("needs 19200 bytes"));
    assert!(Tracker::new(&bad, 0.0, (5.0, 5.0), &o).unwrap_err().contains("the first frame"));
    let e = track_frames(&[f, f], &[0.0], r.bob_px[0], None, &o).unwrap_err();
    assert!(e.contains("2 frames but 1 times"), "{e}");
    assert!(track_frames(&[], &[], (1.0, 1.0), None, &o).is_err());
    // Too few points for a pivot.
    let t = Tracker::new(&f, 0.0, r.bob_px[0], &o).unwrap();
    let e = t.finish(None).unwrap_err();
    assert!(e.contains("give the pivot"), "{e}");
}

// ---- The CLI, end to end on PNG frames. ----

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("the pendulum binary runs")
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pendulum-track-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read_csv(p: &Path) -> (String, Vec<Vec<f64>>) {
    let s = std::fs::read_to_string(p).unwrap();
    let mut lines = s.lines();
    let header = lines.next().unwrap().to_owned();
    let rows = lines.map(|l| l.split(',').map(|c| c.parse::<f64>().unwrap()).collect()).collect();
    (header, rows)
}

/// `render-frames` writes PNGs, times and truth; `track` on them writes the exact header and meets
/// the accuracy; `diagnose` reads the result.
#[test]
fn cli_renders_tracks_and_diagnoses() {
    let d = temp("cli");
    let frames = d.join("frames");
    let o = run(&["render-frames", frames.to_str().unwrap(), "--seconds", "2", "--seed", "4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (th, truth) = read_csv(&frames.join("truth.csv"));
    assert!(th.starts_with("t_s,x_px,y_px,phi_deg"), "{th}");
    assert_eq!(truth.len(), 120);
    let bob = format!("{},{}", truth[0][1].round(), truth[0][2].round());
    let out = d.join("track.csv");
    let times = frames.join("times.txt");
    let o = run(&["track", frames.to_str().unwrap(), "--bob", &bob, "--times", times.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("120 frames") && err.contains("0 lost") && err.contains("fitted"), "{err}");
    let (h, rows) = read_csv(&out);
    assert_eq!(h, "t_s,x_px,y_px,phi_deg,quality");
    assert_eq!(rows.len(), 120);
    let mut se = 0.0;
    for (r, t) in rows.iter().zip(&truth) {
        assert_eq!(r[0], t[0], "times from the file, exactly");
        se += (r[3] - t[3]).powi(2);
    }
    let rms = (se / rows.len() as f64).sqrt();
    eprintln!("CLI on PNG frames: φ error {rms:.4}° RMS");
    assert!(rms < 0.1, "φ error {rms}° RMS");
    // --fps gives i / fps; the same track.
    let out2 = d.join("track-fps.csv");
    let o = run(&["track", frames.to_str().unwrap(), "--bob", &bob, "--fps", "60", "-o", out2.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, rows2) = read_csv(&out2);
    assert_eq!(rows2.len(), 120);
    assert!((rows2[119][0] - 119.0 / 60.0).abs() < 1e-6);
    // diagnose reads the track as it is: φ in degrees from phi_deg.
    // The frames show the paper's plate's motion (the renderer's default): its geometry.
    let o = run(&["diagnose", out.to_str().unwrap(), "--length", "0.4185", "--width", "0.10", "--mass", "0.0498", "--no-forecast", "--no-limits"]);
    let so = String::from_utf8_lossy(&o.stdout).into_owned();
    eprintln!("diagnose: {}\n{}", stderr(&o), so.lines().take(12).collect::<Vec<_>>().join("\n"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(so.contains("angle from 'phi_deg' in degrees"), "{so}");
    // The swing has no effect: the tracker's own error (0.01°, structured) is no evidence of one.
    assert!(so.contains("Verdict: none"), "{so}");
    let _ = std::fs::remove_dir_all(&d);
}

/// JPEG frames (quality 85, as a phone's stills): read and tracked, compression artefacts and all.
#[test]
fn cli_tracks_jpeg_frames() {
    let d = temp("jpeg");
    let png = d.join("png");
    let o = run(&["render-frames", png.to_str().unwrap(), "--width", "640", "--height", "360", "--seconds", "1.5", "--seed", "3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let jpg = d.join("jpg");
    std::fs::create_dir_all(&jpg).unwrap();
    for i in 0..90 {
        let img = image::open(png.join(format!("frame_{i:05}.png"))).unwrap().to_luma8();
        let mut out = std::fs::File::create(jpg.join(format!("frame_{i:05}.jpg"))).unwrap();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 85).encode_image(&img).unwrap();
    }
    let (_, truth) = read_csv(&png.join("truth.csv"));
    let bob = format!("{},{}", truth[0][1].round(), truth[0][2].round());
    let out = d.join("track.csv");
    let o = run(&["track", jpg.to_str().unwrap(), "--bob", &bob, "--fps", "60", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = read_csv(&out);
    assert_eq!(h, "t_s,x_px,y_px,phi_deg,quality");
    assert_eq!(rows.len(), 90);
    let rms = (rows.iter().zip(&truth).map(|(r, t)| (r[3] - t[3]).powi(2)).sum::<f64>() / 90.0).sqrt();
    eprintln!("CLI on JPEG frames (360p, quality 85): φ error {rms:.4}° RMS; {}", stderr(&o).trim());
    assert!(rms < 0.1, "φ error {rms}° RMS");
    let _ = std::fs::remove_dir_all(&d);
}

/// The CLI's bad input: an empty folder, a click outside the frame, a times file of the wrong
/// length or with a bad line, a folder that does not exist; exit code 2 and a message.
#[test]
fn cli_bad_input() {
    let d = temp("bad");
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = run(&["track", empty.to_str().unwrap(), "--bob", "1,1", "--fps", "30"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no PNG or JPEG frames"), "{}", stderr(&o));
    let o = run(&["track", d.join("nope").to_str().unwrap(), "--bob", "1,1", "--fps", "30"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nope"), "{}", stderr(&o));
    let frames = d.join("frames");
    let o = run(&["render-frames", frames.to_str().unwrap(), "--width", "320", "--height", "180", "--seconds", "0.2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let f = frames.to_str().unwrap();
    let o = run(&["track", f, "--bob", "400,20", "--fps", "60"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("outside the 320 × 180 px frame"), "{}", stderr(&o));
    let o = run(&["track", f, "--bob", "abc", "--fps", "60"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--bob"), "{}", stderr(&o));
    let short = d.join("short.txt");
    std::fs::write(&short, "0\n0.1\n").unwrap();
    let o = run(&["track", f, "--bob", "160,100", "--times", short.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("2 times for 12 frames"), "{}", stderr(&o));
    let bad = d.join("bad.txt");
    std::fs::write(&bad, "0\n0.1\nzero point two\n").unwrap();
    let o = run(&["track", f, "--bob", "160,100", "--times", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.txt line 3"), "{}", stderr(&o));
    let o = run(&["track", f, "--bob", "160,100", "--fps", "-3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--fps"), "{}", stderr(&o));
    // A file that is not an image, among the frames.
    std::fs::write(frames.join("frame_00005.png"), b"not a png").unwrap();
    let o = run(&["track", f, "--bob", "160,100", "--fps", "60"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("frame_00005.png"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
}

/// The blind video set (issue 15, "Proof"): the first ten cases of the classic blind series
/// (`none` and each of the nine effects an angle record can show, each hidden at the series'
/// own random strength, on a random plate in air) are rendered as 60 fps videos (640 × 360, the
/// motion from the case's true model: its plate, C, effect and release, the bob held still
/// 0.4 s before it), tracked, and the tracked CSV (as `pendulum track` writes it) replaces the
/// case's record. The diagnosis, told only the geometry, scores each against the hidden truth;
/// nothing in this test looks at a case's effect before `score` has judged it. Asserted: every
/// video tracked with nothing lost, and at least 8 of the 10 verdicts right.
#[test]
fn blind_videos_are_diagnosed() {
    use pendulum::diagnose::blind;
    let mut right = 0;
    let mut lines = Vec::new();
    for index in 0..10 {
        let case = blind::generate(5, index);
        let period = case.truth_params.small_angle_period_s();
        let mut sc = Scene::new(640, 360, 60.0, 10.0 * period + 0.4, 100 + index as u64);
        sc.t_first_s = -0.4;
        sc.params = case.truth_params.clone();
        sc.init = pendulum::model::Initial { phi_rad: case.phi0_deg.to_radians(), omega_rad_s: 0.0 };
        let (_, tr) = track_scene(&sc, None);
        assert_eq!(tr.lost_frames(), 0, "case {index}: frames lost");
        let csv = tr.to_csv();
        let scored = blind::score(blind::Case { csv, ..case }, &|| 0.0);
        right += usize::from(scored.correct);
        let sensor: Vec<&str> = scored.sensor.iter().map(|e| e.name()).collect();
        lines.push(format!(
            "case {index}: truth {} → verdict {}{} (P {:.3}) {}{}",
            scored.case.truth.effect,
            scored.verdict,
            if sensor.is_empty() { String::new() } else { format!(" + sensor {}", sensor.join(", ")) },
            scored.probability,
            if scored.correct { "right" } else { "WRONG" },
            scored.error.as_deref().map(|e| format!(", error: {e}")).unwrap_or_default()
        ));
    }
    eprintln!("{}\nblind videos: {right} of 10 right", lines.join("\n"));
    assert!(right >= 8, "at least 8 of the 10 blind videos diagnosed right: {right}\n{}", lines.join("\n"));
}

/// Bobs small and large, as phones see them: 20 px across (a bob far away), and 120 and 300 px
/// across (a phone held close). No frame lost or doubtful (a large bob's NCC peak is as wide as
/// its edge is a small part of it: its sharpness is judged against the template's own), and
/// positions as good as a small bob's: within 0.05° RMS about the true pivot. About the fitted
/// pivot a large bob does worse (0.105° RMS for the 120 px bob at 720p): the circle fit over a
/// ±27° arc multiplies a radial bias of 0.2–0.3 px that varies along the arc into a pivot ~2 px
/// off, so 0.15° is allowed there (docs/track.md, "Bob size"); clicking the pivot avoids it.
#[test]
fn small_and_large_bobs() {
    for (w, h, r_px, seconds, seed, allowed) in [(1280, 720, 10.0, 3.0, 2, 0.1), (1280, 720, 60.0, 3.0, 1, 0.15), (1920, 1080, 150.0, 1.2, 3, 0.1)] {
        let mut sc = Scene::new(w, h, 60.0, seconds, seed);
        sc.bob_radius_px = r_px;
        let name = format!("{h}p, bob {} px across", 2.0 * r_px);
        let (r, tr) = track_scene(&sc, None);
        let (rms, pivot_err) = report(&name, &r, &tr);
        assert_eq!(tr.lost_frames() + tr.doubtful_frames(), 0, "{name}: {} lost, {} doubtful", tr.lost_frames(), tr.doubtful_frames());
        assert!(rms < allowed, "{name}: φ error {rms}° RMS");
        assert!(pivot_err < 4.0, "{name}: pivot off by {pivot_err} px");
        // The positions about the true pivot.
        let (px, py) = sc.pivot_px;
        let e2: Vec<f64> = tr.points.iter().zip(&r.phi_image_deg).map(|(p, t)| ((p.x_px - px).atan2(p.y_px - py).to_degrees() - t).powi(2)).collect();
        let rms_true = (e2.iter().sum::<f64>() / e2.len() as f64).sqrt();
        let mean_true: f64 =
            tr.points.iter().zip(&r.phi_image_deg).map(|(p, t)| (p.x_px - px).atan2(p.y_px - py).to_degrees() - t).sum::<f64>() / e2.len() as f64;
        eprintln!("   about the true pivot: {rms_true:.4}° RMS, mean {mean_true:+.4}°");
        assert!(rms_true < 0.05, "{name}, about the true pivot: φ error {rms_true}° RMS");
    }
}

/// A background that moves a little: the lower half of the picture, behind the bob's path, sways
/// sideways by ±3 px and ±8 px at 0.4 Hz (a curtain, a branch). The background model is relearned
/// about the bob in every frame, so the coverage centroid holds; the shake follower is not fooled
/// into moving the whole frame.
#[test]
fn a_background_that_moves_a_little() {
    for sway in [3.0, 8.0] {
        let mut sc = Scene::new(1280, 720, 60.0, 3.0, 2);
        sc.background_sway_px = sway;
        let (r, tr) = track_scene(&sc, None);
        let name = format!("720p, background swaying ±{sway} px");
        let (rms, pivot_err) = report(&name, &r, &tr);
        eprintln!("   largest camera shift undone {:.1} px", tr.max_camera_shift_px());
        assert_eq!(tr.lost_frames() + tr.doubtful_frames(), 0, "{name}");
        assert!(rms < 0.1, "{name}: φ error {rms}° RMS");
        assert!(pivot_err < 3.0, "{name}: pivot off by {pivot_err} px");
        assert!(tr.max_camera_shift_px() <= 1.0, "{name}: {} px of shake undone where the camera is still", tr.max_camera_shift_px());
    }
}

/// `pendulum agree` (`track::agree`): a track set against an independent record of the same
/// swing, here the renderer's truth with another tool's conventions (its clock 1.25 s later, φ
/// positive the other way, its zero 0.8° off): the clocks, the sign and the zero are matched and
/// what is left is the tracker's own error. The CLI on a real Tracker export and its converted
/// copy in data/realdata: the same swing, no difference.
#[test]
fn a_track_agrees_with_an_independent_record_of_the_swing() {
    let sc = Scene::new(1280, 720, 60.0, 3.0, 1);
    let (r, tr) = track_scene(&sc, None);
    let (rms, _) = report("720p for agree", &r, &tr);
    let a = pendulum::data::import_csv(tr.to_csv().as_bytes(), &Default::default()).expect("the track imports");
    let b = pendulum::data::Measurement {
        t_s: r.times_s.iter().map(|t| t + 1.25).collect(),
        phi_rad: r.phi_image_deg.iter().map(|p| (-p + 0.8).to_radians()).collect(),
        omega_rad_s: vec![],
        report: Default::default(),
    };
    let g = pendulum::track::agree::agree(&a, &b, 3.0).expect("they overlap");
    eprintln!("{}", g.describe());
    assert!((g.time_shift_s - 1.25).abs() < 1e-3, "{g:?}");
    assert!((g.gain + 1.0).abs() < 2e-3 && (g.offset_deg - 0.8).abs() < 0.05, "{g:?}");
    assert!(g.rms_deg < 1.5 * rms + 0.005, "the difference {} ° RMS, the tracker's error {rms}°", g.rms_deg);

    let o = run(&["agree", "data/realdata/tracker_string_86deg_371s.csv", "tests/fixtures/import/raw/yyzcr_pendulum_data_from_tracker.txt"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.contains("B's clock is +0.0000 s from A's") && out.contains("agree within their noise"), "{out}");
    let o = run(&["agree", "no-such-file.csv", "data/realdata/tracker_string_86deg_371s.csv"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot read no-such-file.csv"), "{}", stderr(&o));
}
