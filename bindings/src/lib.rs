//! WebAssembly bindings of the `pendulum` crate for the static web page.
//!
//! Placeholder surface: only `version()` and the start hook. The real bindings come later.

use wasm_bindgen::prelude::*;

/// Version of this crate, e.g. for the page's footer.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// Runs once when the module is instantiated: route Rust panics to the browser console.
#[wasm_bindgen(start)]
pub fn start() {
    #[cfg(feature = "console_error_panic_hook")]
    console_error_panic_hook::set_once();
}

#[cfg(test)]
mod tests {
    #[test]
    fn version_is_cargo_version() {
        assert_eq!(super::version(), env!("CARGO_PKG_VERSION"));
    }
}
