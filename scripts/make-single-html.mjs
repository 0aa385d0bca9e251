// Writes ONE self-contained HTML file that works from file:// (no server):
//   node scripts/make-single-html.mjs [index.html] [dist/pendulum.html]
// - <link rel="stylesheet" href="local.css"> becomes <style>…</style>;
// - <script type="module" src="local.js"> becomes an inline module; its imports of local .js files
//   (the wasm-bindgen glue in www/pkg/) become data: URLs (one level deep: those files must not
//   import further local files);
// - every www/pkg/*_bg.wasm is embedded as base64 in <script type="application/wasm;base64"
//   id="pendulum-wasm">, which the page passes to init({ module_or_path: bytes }).
import { readFileSync, writeFileSync, mkdirSync, existsSync } from 'node:fs';
import { dirname, resolve, join } from 'node:path';

const [input = 'index.html', output = 'dist/pendulum.html'] = process.argv.slice(2);
const root = dirname(resolve(input));
let html = readFileSync(input, 'utf8');
const isLocal = (url) => !/^[a-z][a-z0-9+.-]*:|^\/\//i.test(url);
const safe = (code) => code.replace(/<\/(script|style)/gi, '<\\/$1');

html = html.replace(/<link\b[^>]*\brel=["']?stylesheet["']?[^>]*>/gi, (tag) => {
  const href = /\bhref=["']([^"']+)["']/i.exec(tag)?.[1];
  if (!href || !isLocal(href)) return tag;
  return `<style>\n${safe(readFileSync(join(root, href), 'utf8'))}</style>`;
});

let wasmFiles = [];
html = html.replace(/<script\b([^>]*)\bsrc=["']([^"']+)["']([^>]*)><\/script>/gi, (tag, pre, src, post) => {
  if (!isLocal(src)) return tag;
  const file = join(root, src);
  let code = readFileSync(file, 'utf8');
  code = code.replace(/(\bfrom\s*|\bimport\s*\(?\s*)(["'])(\.\.?\/[^"']+\.js)\2/g, (m, kw, q, spec) => {
    const dep = join(dirname(file), spec);
    const depCode = readFileSync(dep, 'utf8');
    if (/\bfrom\s*["']\.\.?\//.test(depCode)) throw new Error(`${dep}: nested local imports are not supported`);
    const wasm = dep.replace(/\.js$/, '_bg.wasm');
    if (existsSync(wasm)) wasmFiles.push(wasm);
    return `${kw}${q}data:text/javascript;base64,${Buffer.from(depCode).toString('base64')}${q}`;
  });
  return `<script${pre}${post}>\n${safe(code)}</script>`;
});

if (wasmFiles.length !== 1) throw new Error(`expected one wasm-bindgen module, found ${wasmFiles.length}`);
const b64 = readFileSync(wasmFiles[0]).toString('base64');
html = html.replace(/<\/head>/i, `<script type="application/wasm;base64" id="pendulum-wasm">${b64}</script>\n</head>`);

mkdirSync(dirname(resolve(output)), { recursive: true });
writeFileSync(output, html);
console.log(`[single-html] ${output}: ${(Buffer.byteLength(html) / 1024).toFixed(1)} KiB (wasm ${wasmFiles[0]})`);
