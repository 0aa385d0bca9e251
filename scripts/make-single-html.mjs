// Writes ONE self-contained HTML file that works from file:// (no server):
//   node scripts/make-single-html.mjs [index.html] [dist/pendulum.html]
//
// file:// pages cannot load ES modules or fetch the wasm, so everything is embedded:
// - <link rel="stylesheet" href="local.css"> becomes an inline <style>;
// - the module graph of <script type="module" src="www/main.js"> (imports of local .js files,
//   followed recursively) is embedded as inert base64 blocks
//   <script type="text/x-pendulum-module" data-path="…">, each import specifier replaced by a
//   placeholder; a small inline bootstrap module turns them into blob: URLs (dependencies first),
//   fills in the placeholders and imports www/main.js;
// - www/worker.js becomes a classic worker script (see below) in the same kind of block;
// - www/pkg/*_bg.wasm is embedded as base64 in <script type="application/wasm;base64"
//   id="pendulum-wasm">; the page compiles it and passes the module to the worker;
// - the Content-Security-Policy is rewritten for this file (scripts/csp.mjs singleFile()): the
//   bootstrap script and the style are allowed by their SHA-256 hashes, modules and the worker only
//   from blob: URLs the page made itself, nothing from the network (default-src 'none').
import { readFileSync, writeFileSync, mkdirSync, existsSync } from 'node:fs';
import { dirname, resolve, join, relative } from 'node:path';
import { sha256, singleFile, setCsp } from './csp.mjs';

const [input = 'index.html', output = 'dist/pendulum.html'] = process.argv.slice(2);
const root = dirname(resolve(input));
let html = readFileSync(input, 'utf8');
const isLocal = (url) => !/^[a-z][a-z0-9+.-]*:|^\/\//i.test(url);
const b64 = (buf) => Buffer.from(buf).toString('base64');
const rel = (file) => relative(root, file).split('\\').join('/');

// ---- styles ------------------------------------------------------------------------------------
const styleHashes = [];
html = html.replace(/<link\b[^>]*\brel=["']?stylesheet["']?[^>]*>/gi, (tag) => {
  const href = /\bhref=["']([^"']+)["']/i.exec(tag)?.[1];
  if (!href || !isLocal(href)) throw new Error(`${tag}: only local stylesheets can be inlined`);
  const css = `\n${readFileSync(join(root, href), 'utf8').replace(/<\/style/gi, '<\\/style')}`;
  styleHashes.push(sha256(css));
  return `<style>${css}</style>`;
});

// ---- module graph ------------------------------------------------------------------------------
const IMPORT = /(\bfrom\s*|\bimport\s*\(?\s*)(["'])(\.\.?\/[^"']+\.js)\2/g;
const modules = new Map(); // path -> rewritten code, in dependency order (leaves first)
function addModule(file) {
  const path = rel(file);
  if (modules.has(path)) return path;
  modules.set(path, null); // mark (cycles would stop here)
  const code = readFileSync(file, 'utf8').replace(IMPORT, (m, kw, q, spec) => {
    const dep = addModule(join(dirname(file), spec));
    return `${kw}${q}%%MOD:${dep}%%${q}`;
  });
  modules.delete(path);
  modules.set(path, code);
  return path;
}
let entry = null;
html = html.replace(/<script\b[^>]*\btype=["']module["'][^>]*\bsrc=["']([^"']+)["'][^>]*><\/script>/gi, (tag, src) => {
  if (!isLocal(src)) throw new Error(`${tag}: only local scripts can be inlined`);
  entry = addModule(join(root, src));
  return '%%BOOTSTRAP%%';
});
if (!entry) throw new Error('no <script type="module" src="…"> found');

// The worker: Chromium refuses *module* workers from blob: URLs on file:// pages (opaque origin),
// but runs classic ones, so the worker is rebuilt as one classic script: the wasm-bindgen glue
// with its `export`s and `import.meta` removed, then worker.js with its one import replaced.
const GLUE = 'www/pkg/pendulum_web.js';
const workerFile = join(root, 'www', 'worker.js');
let classicWorker = null;
if (existsSync(workerFile)) {
  const glue = readFileSync(join(root, GLUE), 'utf8')
    .replace(/^export\s+(?=(async\s+)?function\b|class\b|const\b|let\b)/gm, '')
    .replace(/^export\s*\{[^}]*\};?[ \t]*$/m, '')
    .replace(/import\.meta\.url/g, 'self.location.href');
  if (/^\s*export\b|^\s*import\s+[\w{*'"]/m.test(glue)) throw new Error(`${GLUE}: an import/export is left after rewriting it as a classic script`);
  let body = readFileSync(workerFile, 'utf8');
  const imp = /^import\s+init\s*,\s*\{[^}]*\}\s*from\s*['"]\.\/pkg\/pendulum_web\.js['"];?[ \t]*$/m;
  if (!imp.test(body)) throw new Error('www/worker.js: expected `import init, { … } from \'./pkg/pendulum_web.js\'`');
  body = body.replace(imp, 'const init = __wbg_init;');
  if (/^\s*export\b|^\s*import\s+[\w{*'"]/m.test(body)) throw new Error('www/worker.js: only the one import of the glue is supported here');
  classicWorker = `${glue}\n${body}`;
}

// The video part (issue 15): its classic worker (mediabunny's demuxers, the no-modules glue of
// bindings-video and www/video-worker.js, concatenated) and its wasm, as inert base64 blocks that
// the page decodes only when a video is dropped (PENDULUM_BUNDLE.video).
const VIDEO = ['www/pkg-video/demux.js', 'www/pkg-video/pendulum_video.js', 'www/video-worker.js'];
const VIDEO_WASM = 'www/pkg-video/pendulum_video_bg.wasm';
let videoBlocks = '';
if (existsSync(join(root, VIDEO_WASM))) {
  const code = VIDEO.map((f) => readFileSync(join(root, f), 'utf8')).join('\n;\n');
  videoBlocks = `<script type="text/x-pendulum-video" id="pendulum-video-worker">${b64(code)}</script>\n` +
    `<script type="application/wasm;base64" id="pendulum-video-wasm">${b64(readFileSync(join(root, VIDEO_WASM)))}</script>`;
}

const wasmFiles = [...modules.keys()].map((p) => join(root, p.replace(/\.js$/, '_bg.wasm'))).filter(existsSync);
if (wasmFiles.length !== 1) throw new Error(`expected one wasm-bindgen module, found ${wasmFiles.length}`);

const all = [...modules];
if (classicWorker) all.push(['www/worker.classic.js', classicWorker]);
const blocks = all.map(([path, code]) => `<script type="text/x-pendulum-module" data-path="${path}">${b64(code)}</script>`).join('\n');
const bootstrap = `
const bytes = (s) => Uint8Array.from(atob(s.trim()), (c) => c.charCodeAt(0));
const urls = {};
for (const el of document.querySelectorAll('script[type="text/x-pendulum-module"]')) {
  const code = new TextDecoder().decode(bytes(el.textContent)).replace(/%%MOD:([^%]+)%%/g, (m, p) => urls[p]);
  urls[el.dataset.path] = URL.createObjectURL(new Blob([code], { type: 'text/javascript' }));
}
const worker = urls['www/worker.classic.js'] && { url: urls['www/worker.classic.js'], type: 'classic' };
const block = (id) => document.getElementById(id);
const video = block('pendulum-video-worker') && {
  workerUrl: () => URL.createObjectURL(new Blob([bytes(block('pendulum-video-worker').textContent)], { type: 'text/javascript' })),
  wasmBytes: () => bytes(block('pendulum-video-wasm').textContent),
};
globalThis.PENDULUM_BUNDLE = { urls, worker, video, wasmBytes: () => bytes(block('pendulum-wasm').textContent) };
await import(urls[${JSON.stringify(entry)}]);
`;
const wasmBlock = `<script type="application/wasm;base64" id="pendulum-wasm">${b64(readFileSync(wasmFiles[0]))}</script>`;
html = html.replace('%%BOOTSTRAP%%', () => `${blocks}\n${wasmBlock}\n${videoBlocks}\n<script type="module">${bootstrap}</script>`);

// ---- Content-Security-Policy for the single file -----------------------------------------------
html = setCsp(html, singleFile(sha256(bootstrap), styleHashes));

mkdirSync(dirname(resolve(output)), { recursive: true });
writeFileSync(output, html);
console.log(`[single-html] ${output}: ${(Buffer.byteLength(html) / 1024).toFixed(1)} KiB (${modules.size} modules, wasm ${rel(wasmFiles[0])})`);
