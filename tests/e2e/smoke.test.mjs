// Smoke test of the web build (run by scripts/test.sh after scripts/build-web.sh):
//   node --test tests/e2e/
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdir, access } from 'node:fs/promises';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { ROOT, SCREENSHOTS, startServer, launchBrowser, watch, foreignRequests, expectedVersion } from './helpers.mjs';

let server, browser, version;

before(async () => {
  await mkdir(SCREENSHOTS, { recursive: true });
  version = await expectedVersion();
  server = await startServer();
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.close();
});

async function checkPage(url, origin, shot) {
  const page = await browser.newPage({ viewport: { width: 1000, height: 600 } });
  const log = watch(page);
  try {
    const res = await page.goto(url, { waitUntil: 'load' });
    assert.ok(res === null || res.ok(), `HTTP ${res?.status()} for ${url}`);
    await page.waitForFunction(() => document.documentElement.dataset.ready === 'true', null, { timeout: 15_000 })
      .catch(() => assert.fail(`page never became ready; errors: ${log.errors.join(' | ') || 'none'}`));
    assert.equal((await page.textContent('#version')).trim(), version, 'wasm version() shown on the page');
    await page.screenshot({ path: join(SCREENSHOTS, shot), fullPage: true });
    assert.deepEqual(log.errors, [], 'no console errors');
    assert.deepEqual(log.failed, [], 'no failed requests');
    assert.deepEqual(foreignRequests(log.requests, origin), [], 'no requests to other origins');
  } finally {
    await page.close();
  }
}

test('served page loads the wasm and shows version()', async () => {
  await checkPage(server.url, new URL(server.url).origin, 'smoke-served.png');
});

test('dist/pendulum.html works from file:// with no server', async () => {
  const file = join(ROOT, 'dist', 'pendulum.html');
  await access(file).catch(() => assert.fail(`${file} missing: run scripts/build-web.sh`));
  await checkPage(pathToFileURL(file).href, 'file:', 'smoke-file.png');
});
