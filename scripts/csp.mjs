// The page's Content-Security-Policy, in one place (used by index.html and the single file).
//
//   node scripts/csp.mjs --check index.html   exit 1 if index.html's CSP meta tag is not served()
//   node scripts/csp.mjs --write index.html   rewrite it
//
// Why style hashes: plotters 0.3.7 (wasm32) measures legend text by inserting a <span> with
// style="display: inline-block; font-family:…; font-style:…; font-size: Npx; position: fixed;
// top: 100%" (MultiLineText → FontDesc::box_size). Everything else is measured through our
// backend (bindings/src/probe.rs, canvas measureText). Those style strings depend only on the font
// size, which pendulum::plot keeps to whole pixels in 10..22, so 'unsafe-hashes' with their
// hashes allows exactly those attributes and nothing else (no 'unsafe-inline').
import { createHash } from 'node:crypto';
import { readFileSync, writeFileSync } from 'node:fs';

export const sha256 = (text) => `'sha256-${createHash('sha256').update(text, 'utf8').digest('base64')}'`;

/** Hashes of the style attributes plotters' web font measurement sets (font sizes 8..32 px). */
export function legendStyleHashes() {
  const out = [];
  for (let px = 8; px <= 32; px++) {
    out.push(sha256(`display: inline-block; font-family:sans-serif; font-style:normal; font-size: ${px}px; position: fixed; top: 100%`));
  }
  return out;
}

const common = ["object-src 'none'", "base-uri 'none'", "form-action 'none'"];

/** The served page: its own files only; wasm compilation allowed. */
export function served() {
  return [
    "default-src 'self'",
    "script-src 'self' 'wasm-unsafe-eval'",
    `style-src 'self' 'unsafe-hashes' ${legendStyleHashes().join(' ')}`,
    "img-src 'self' data: blob:",
    "worker-src 'self'",
    "connect-src 'self'",
    ...common,
  ].join('; ');
}

/** The single file: the bootstrap script and the inline style by hash; modules and the worker
 * only from blob: URLs the page made itself; nothing from any network. */
export function singleFile(bootstrapHash, styleHashes) {
  return [
    "default-src 'none'",
    `script-src ${bootstrapHash} blob: 'wasm-unsafe-eval'`,
    `style-src ${styleHashes.join(' ')} 'unsafe-hashes' ${legendStyleHashes().join(' ')}`,
    'img-src data: blob:',
    'worker-src blob:',
    "connect-src 'none'",
    ...common,
  ].join('; ');
}

const META = /<meta http-equiv="Content-Security-Policy" content="[^"]*">/i;
export const metaTag = (csp) => `<meta http-equiv="Content-Security-Policy" content="${csp}">`;

/** `html` with its CSP meta tag replaced by `csp` (throws if it has none). */
export function setCsp(html, csp) {
  if (!META.test(html)) throw new Error('no <meta http-equiv="Content-Security-Policy"> tag');
  return html.replace(META, () => metaTag(csp));
}

if (import.meta.url === `file://${process.argv[1]}`) {
  const [mode, file = 'index.html'] = process.argv.slice(2);
  const html = readFileSync(file, 'utf8');
  const want = setCsp(html, served());
  if (mode === '--write') {
    writeFileSync(file, want);
    console.log(`[csp] ${file}: Content-Security-Policy written`);
  } else if (mode === '--check') {
    if (want !== html) {
      console.error(`[csp] ${file}: the Content-Security-Policy differs from scripts/csp.mjs served(); run node scripts/csp.mjs --write ${file}`);
      process.exit(1);
    }
    console.log(`[csp] ${file}: Content-Security-Policy up to date`);
  } else {
    console.log(served());
  }
}
