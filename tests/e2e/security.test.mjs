// The page's Content-Security-Policy in action: injected inline script and inline event handlers
// do not run (served page and the single-file build from file://), and each attempt is reported
// as a CSP violation. Run by scripts/test.sh after the web build:  node --test tests/e2e/
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { ROOT, startServer, launchBrowser, openApp, foreignRequests } from './helpers.mjs';

let server, browser;
before(async () => {
  server = await startServer();
  browser = await launchBrowser();
});
after(async () => {
  await browser?.close();
  await server?.close();
});

/** Try three injections; return what ran and the CSP violations seen. */
async function inject(page) {
  return page.evaluate(async () => {
    const violations = [];
    document.addEventListener('securitypolicyviolation', (e) => violations.push(e.violatedDirective));
    globalThis.__pwned = [];
    // 1. A script element with inline code, added through the DOM.
    const s = document.createElement('script');
    s.textContent = 'globalThis.__pwned.push("inline script")';
    document.body.appendChild(s);
    // 2. An inline event handler on an image that fails to load.
    const div = document.createElement('div');
    div.innerHTML = '<img src="data:image/png;base64,AAAA" onerror="globalThis.__pwned.push(\'onerror\')">';
    document.body.appendChild(div);
    // 3. A javascript: URL followed by a click.
    const a = document.createElement('a');
    a.href = 'javascript:globalThis.__pwned.push("javascript: url")';
    document.body.appendChild(a);
    a.click();
    await new Promise((r) => setTimeout(r, 300));
    return { ran: globalThis.__pwned, violations };
  });
}

for (const [name, url] of [['served', () => server.url], ['file://', () => pathToFileURL(join(ROOT, 'dist', 'pendulum.html')).href]]) {
  test(`CSP blocks injected inline script, handlers and javascript: URLs (${name})`, async () => {
    const { page, log } = await openApp(browser, url());
    try {
      const csp = await page.$eval('meta[http-equiv=Content-Security-Policy]', (m) => m.content);
      assert.doesNotMatch(csp, /unsafe-inline/);
      const { ran, violations } = await inject(page);
      assert.deepEqual(ran, [], `injected code ran: ${ran.join(', ')}`);
      assert.ok(violations.length >= 2, `expected CSP violations for the inline script and handler, saw: ${violations.join(', ')}`);
      assert.ok(violations.every((v) => v.startsWith('script-src')), violations.join(', '));
      const origin = name === 'served' ? new URL(server.url).origin : 'file:';
      assert.deepEqual(foreignRequests(log.requests, origin), [], 'no request leaves the origin');
    } finally {
      await page.close();
    }
  });
}
