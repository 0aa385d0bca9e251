import assert from 'node:assert/strict';
// Shared helpers of the e2e tests: a static file server on a free loopback port, and Debian's
// Chromium driven by playwright-core (never `npx playwright install`: no downloads here).
import { createServer } from 'node:http';
import { mkdir, readFile, stat } from 'node:fs/promises';
import { before, after } from 'node:test';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export const ROOT = resolve(fileURLToPath(new URL('../..', import.meta.url)));
export const SCREENSHOTS = join(ROOT, 'out', 'screenshots');

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8', '.css': 'text/css; charset=utf-8',
  '.wasm': 'application/wasm', '.json': 'application/json', '.svg': 'image/svg+xml',
  '.png': 'image/png', '.csv': 'text/csv; charset=utf-8', '.txt': 'text/plain; charset=utf-8',
  '.woff2': 'font/woff2', '.ttf': 'font/ttf',
};

/** Serves ROOT on 127.0.0.1:<free port>. Returns { url, close }. */
export async function startServer(root = ROOT) {
  const server = createServer(async (req, res) => {
    try {
      let path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
      let file = normalize(join(root, path));
      if (file !== root && !file.startsWith(root + sep)) throw Object.assign(new Error(), { code: 'EACCES' });
      if ((await stat(file)).isDirectory()) file = join(file, 'index.html');
      const body = await readFile(file);
      res.writeHead(200, { 'content-type': TYPES[extname(file)] ?? 'application/octet-stream', 'cache-control': 'no-store' });
      res.end(body);
    } catch (e) {
      res.writeHead(e.code === 'EACCES' ? 403 : 404).end();
    }
  });
  await new Promise((ok, fail) => server.once('error', fail).listen(0, '127.0.0.1', ok));
  const { port } = server.address();
  return { url: `http://127.0.0.1:${port}/`, close: () => new Promise((ok) => server.close(ok)) };
}

// Keeps Chromium quiet on a closed network (see shared notes/toolchain.md).
export const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--disable-dev-shm-usage',
];

export function launchBrowser() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    headless: true,
    args: CHROMIUM_ARGS,
  });
}

/** Records console errors, page errors, failed requests and every requested URL of a page. */
export function watch(page) {
  const log = { errors: [], requests: [], failed: [] };
  page.on('console', (m) => { if (m.type() === 'error') log.errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => log.errors.push(`pageerror: ${e.message}`));
  page.on('request', (r) => log.requests.push(r.url()));
  page.on('requestfailed', (r) => log.failed.push(`${r.url()} (${r.failure()?.errorText})`));
  return log;
}

/** Requests that leave the page's own origin (data:/blob: URLs are not requests to any origin). */
export function foreignRequests(requests, origin) {
  return requests.filter((u) => {
    const url = new URL(u);
    if (url.protocol === 'data:' || url.protocol === 'blob:') return false;
    return origin === 'file:' ? url.protocol !== 'file:' : url.origin !== origin;
  });
}

/** Fails unless the page logged no error, no request failed and none left `origin`. */
export function assertClean(log, origin) {
  assert.deepEqual(log.errors, [], 'no console errors, CSP violations, page errors or dialogs');
  assert.deepEqual(log.failed, [], 'no failed requests');
  assert.deepEqual(foreignRequests(log.requests, origin), [], 'no request leaves the page’s origin');
}

/** textContent of the element at `sel`. */
export const text = (page, sel) => page.textContent(sel);
/** A data attribute of the document element. */
export const attr = (page, name) => page.evaluate((n) => document.documentElement.dataset[n], name);

/** The version the wasm `version()` must report: bindings/Cargo.toml's package version. */
export async function expectedVersion() {
  const toml = await readFile(join(ROOT, 'bindings', 'Cargo.toml'), 'utf8');
  return /^version\s*=\s*"([^"]+)"/m.exec(toml)[1];
}

// ---- page helpers of the app tests ---------------------------------------------------------

/** Opens `url` in a new page, waits until the app says it is ready; returns { page, log }. */
export async function openApp(browser, url, { width = 1440, height = 900, dpr = 1 } = {}) {
  const page = await browser.newPage({ viewport: { width, height }, deviceScaleFactor: dpr });
  const log = watch(page);
  page.on('dialog', (d) => { log.errors.push(`dialog: ${d.message()}`); d.dismiss(); });
  // Content-Security-Policy violations (e.g. an inline style) as console errors, so that every
  // test's clean-log check fails on them.
  await page.addInitScript(() => document.addEventListener('securitypolicyviolation', (e) => {
    console.error(`CSP violation: ${e.violatedDirective} blocked ${e.blockedURI || 'inline'} ${e.sample || ''}`);
  }));
  await page.goto(url, { waitUntil: 'load' });
  await page.waitForFunction(() => document.documentElement.dataset.ready === 'true', null, { timeout: 15_000 })
    .catch(() => { throw new Error(`page never became ready; errors: ${log.errors.join(' | ') || 'none'}`); });
  await page.waitForFunction(() => document.documentElement.dataset.worker, null, { timeout: 15_000 });
  return { page, log };
}

/** FNV-1a hash and count of non-background pixels of a canvas (selector). */
export function canvasStats(page, selector) {
  return page.$eval(selector, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let h = 2166136261, ink = 0;
    for (let i = 0; i < d.length; i += 4) {
      h = Math.imul(h ^ (d[i] | (d[i + 1] << 8) | (d[i + 2] << 16)), 16777619);
      if (d[i + 3] > 0 && (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200)) ink++;
    }
    return { hash: h >>> 0, ink, width: c.width, height: c.height };
  });
}

/** Picks `file` in the page's file input and waits for the import to finish (ok or error). */
export async function importFile(page, file) {
  const seq = await page.evaluate(() => Number(document.documentElement.dataset.importSeq ?? 0));
  await page.setInputFiles('#file', file);
  await page.waitForFunction((s) => Number(document.documentElement.dataset.importSeq ?? 0) > s, seq, { timeout: 10_000 });
}

/** Waits for the comparison started by an import to end; returns 'done' or 'error'. */
export async function compareOutcome(page) {
  await page.waitForFunction(() => ['done', 'error'].includes(document.documentElement.dataset.compare), null, { timeout: 30_000 });
  return page.evaluate(() => document.documentElement.dataset.compare);
}

/** Waits for the diagnosis that was started to end; returns 'done' or 'error'. */
export async function diagnosisOutcome(page, timeout = 60_000) {
  await page.waitForFunction(() => ['done', 'error'].includes(document.documentElement.dataset.diagnose), null, { timeout });
  return page.evaluate(() => document.documentElement.dataset.diagnose);
}

/** The served page and one browser shared by the tests of a file: registers node:test's
 * before (screenshot folder, server, browser) and after (both closed); the returned object's
 * `server`, `browser` and `origin` are set once `before` has run. */
export function sharedApp() {
  const env = {};
  before(async () => {
    await mkdir(SCREENSHOTS, { recursive: true });
    env.server = await startServer();
    env.origin = new URL(env.server.url).origin;
    env.browser = await launchBrowser();
  });
  after(async () => {
    await env.browser?.close();
    await env.server?.close();
  });
  return env;
}
