//! Browser tests: `cargo test -p pendulum-web --target wasm32-unknown-unknown`
//! (runner wasm-bindgen-test-runner from .cargo/config.toml; CHROMEDRIVER=/usr/bin/chromedriver).
#![cfg(target_arch = "wasm32")]

use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn version_is_not_empty() {
    assert!(!pendulum_web::version().is_empty());
}
