//! Native throughput of the video tracker (issue 15, "Speed and memory"): frames per second at
//! 720p and 1080p (and a large bob at 1080p), 8-bit grey frames already decoded (decoding is the page's or the CLI's cost,
//! not the tracker's).
//!
//! Run: `cargo bench --bench track` (about 30 s after the build on 2 cores). Criterion reports the
//! throughput in elements (frames) per second; `docs/track.md` quotes one run.
//! `cargo test --bench track` runs each benchmark once as a smoke test.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput};

use pendulum::track::render::{Render, Scene};
use pendulum::track::{Frame, TrackOptions, Tracker};

/// One second at 60 fps from the release: the bob goes from rest to full speed (blur, the widest
/// smear) and the background is learned as in any record.
fn frames(w: usize, h: usize, bob_radius_px: Option<f64>) -> (Render, Vec<Vec<u8>>) {
    let mut sc = Scene::new(w, h, 60.0, 1.0, 1);
    if let Some(r) = bob_radius_px {
        sc.bob_radius_px = r;
    }
    let r = Render::new(&sc).expect("scene renders");
    let f = (0..r.frames())
        .map(|i| {
            let mut b = Vec::new();
            r.frame(i, &mut b);
            b
        })
        .collect();
    (r, f)
}

fn track_all(r: &Render, frames: &[Vec<u8>], w: usize, h: usize, opts: &TrackOptions) -> usize {
    let f0 = Frame { width: w, height: h, channels: 1, data: &frames[0] };
    let click = (r.bob_px[0].0.round(), r.bob_px[0].1.round());
    let mut t = Tracker::new(&f0, r.times_s[0], click, opts).expect("tracker starts");
    for (i, d) in frames.iter().enumerate().skip(1) {
        t.push(&Frame { width: w, height: h, channels: 1, data: d }, r.times_s[i]).expect("frame tracked");
    }
    t.finish(None).expect("track finished").lost_frames()
}

fn bench_track(c: &mut Criterion) {
    let mut g = c.benchmark_group("track");
    g.sample_size(10);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(6));
    // The default (camera-shake follower on) and without it: what following shake costs.
    let still = TrackOptions { stabilise: false, ..TrackOptions::default() };
    for (name, w, h) in [("720p_60_frames", 1280, 720), ("1080p_60_frames", 1920, 1080)] {
        let (r, f) = frames(w, h, None);
        g.throughput(Throughput::Elements(f.len() as u64));
        for (suffix, opts) in [("", TrackOptions::default()), ("_no_stabilise", still.clone())] {
            assert_eq!(track_all(&r, &f, w, h, &opts), 0, "{name}{suffix}: no frame lost");
            g.bench_function(format!("{name}{suffix}"), |b| b.iter(|| black_box(track_all(&r, &f, w, h, &opts))));
        }
    }
    // A large bob (a phone held close: 300 px across at 1080p): the template disc grows with it
    // (351 px across), and the NCC's cost with its area.
    let (r, f) = frames(1920, 1080, Some(150.0));
    g.throughput(Throughput::Elements(f.len() as u64));
    assert_eq!(track_all(&r, &f, 1920, 1080, &TrackOptions::default()), 0, "large bob: no frame lost");
    g.bench_function("1080p_60_frames_bob_300px", |b| b.iter(|| black_box(track_all(&r, &f, 1920, 1080, &TrackOptions::default()))));
    g.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench_track(&mut c);
    c.final_summary();
}
