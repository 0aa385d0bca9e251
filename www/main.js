// Smoke page entry point (placeholder for the real page).
// Served: loads ./pkg/pendulum_web_bg.wasm next to the wasm-bindgen glue.
// Single file (dist/pendulum.html, scripts/make-single-html.mjs): the wasm is embedded as base64 in
// <script type="application/wasm;base64" id="pendulum-wasm">, since file:// cannot fetch it.
import init, { version } from './pkg/pendulum_web.js';

function embeddedWasm() {
  const el = document.getElementById('pendulum-wasm');
  if (!el) return undefined;
  const bin = atob(el.textContent.trim());
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return bytes;
}

const bytes = embeddedWasm();
await init(bytes ? { module_or_path: bytes } : undefined);
document.getElementById('version').textContent = version();
document.documentElement.dataset.ready = 'true';
