//! Plate pendulum in transient fluid flow.
//!
//! An implementation of "Action of pendulum in transient fluid flow" (the seed paper, see
//! `docs/paper.md`): a thin plate swinging about its top edge in still air, in time-varying flow,
//! and with a spring and a generator that harvests power.
//!
//! Layering (nothing below imports from above):
//! - [`model`]: the paper's equations, flow profiles, generator control and unmodelled effects;
//! - [`data`]: importing measured records (phyphox, Tracker, Vernier, PASCO, plain CSV);
//! - [`plot`]: drawing against any plotters backend (PNG, SVG, browser canvas);
//! - [`integrate`]: one adaptive Dormand–Prince 5(4) solver with dense output and events;
//! - [`sim`]: running a model into a sampled trajectory with energy bookkeeping;
//! - [`track`]: tracking a bob in video frames to φ(t), and synthetic frames with a known truth.
//!
//! The crate knows nothing of the browser; the wasm bindings live in `bindings/`.

// NaN-explicit range checks are written `!(x > 0.0)` on purpose: they reject NaN too, which
// the `partial_cmp` form clippy suggests would hide.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]

pub mod data;
pub mod diagnose;
pub mod fit;
pub mod integrate;
pub mod model;
pub mod order;
pub mod paper;
pub mod par;
pub mod plot;
pub mod sim;
pub mod sweep;
// The tracker is pure Rust and builds for wasm32 (`--features track-wasm`), but stays out of the
// page's main wasm, which must not grow: even unused, its presence changes how the shared code
// is inlined (+42 bytes gzipped). The page's video part is to load it as its own module.
#[cfg(any(not(target_arch = "wasm32"), feature = "track-wasm"))]
pub mod track;
pub mod trig;
