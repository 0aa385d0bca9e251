//! The integration tests, one module per file, in one binary (Cargo.toml: `autotests = false`):
//! `cargo test --test all MODULE::` runs one file's, e.g. `cargo test --release --test all calibration::`.

mod advice;
mod calibration;
mod cli;
mod diagnose;
mod end;
mod fit;
mod gyroscope;
mod hardening;
mod import;
mod limits;
mod physics;
mod plot;
mod realdata;
mod shooting;
mod track;
mod workers;
