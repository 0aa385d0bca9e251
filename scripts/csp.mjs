// The page's Content-Security-Policy, in one place (used by index.html and the single file).
//
//   node scripts/csp.mjs --check index.html   exit 1 if index.html's CSP meta tag is not served()
//   node scripts/csp.mjs --write index.html   rewrite it
//
// No inline styles at all: the page's own stylesheet ('self'), in the single file that stylesheet
// inlined and allowed by its hash. Chart text is measured through the canvas (bindings/src/
// measure.rs) and pendulum::plot draws legends as plain text, so plotters' DOM text measurement
// (a <span style=…> per string, which needed 'unsafe-hashes' and a hash per font size) is never
// used. The page sets colours only through the CSSOM (element.style.x = …), which style-src does
// not govern.
import { createHash } from 'node:crypto';
import { readFileSync, writeFileSync } from 'node:fs';

export const sha256 = (text) => `'sha256-${createHash('sha256').update(text, 'utf8').digest('base64')}'`;

const common = ["object-src 'none'", "base-uri 'none'", "form-action 'none'"];

/** The served page: its own files only; wasm compilation allowed. */
export function served() {
  return [
    "default-src 'self'",
    "script-src 'self' 'wasm-unsafe-eval'",
    "style-src 'self'",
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
    `style-src ${styleHashes.join(' ')}`,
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
    if (/'unsafe-(inline|hashes)'/.test(served())) {
      console.error("[csp] served(): no 'unsafe-inline' or 'unsafe-hashes' (see the comment at the top)");
      process.exit(1);
    }
    if (want !== html) {
      console.error(`[csp] ${file}: the Content-Security-Policy differs from scripts/csp.mjs served(); run node scripts/csp.mjs --write ${file}`);
      process.exit(1);
    }
    console.log(`[csp] ${file}: Content-Security-Policy up to date`);
  } else {
    console.log(served());
  }
}
