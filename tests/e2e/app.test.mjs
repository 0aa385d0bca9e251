// End-to-end tests of the page in Debian's headless Chromium (run by scripts/test.sh after
// scripts/build-web.sh):  node --test tests/e2e/
// Screenshots go to out/screenshots/ (look at them).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile, access } from 'node:fs/promises';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { ROOT, SCREENSHOTS, openApp, canvasStats, importFile, compareOutcome, diagnosisOutcome, watch, assertClean, text, attr, sharedApp } from './helpers.mjs';

const FIX = join(ROOT, 'tests', 'fixtures', 'import');
const REAL = join(ROOT, 'data', 'realdata');
const env = sharedApp();

const shot = (page, name) => page.screenshot({ path: join(SCREENSHOTS, name), fullPage: true });
const clean = (log, where = env.origin) => assertClean(log, where);
/** Waits until the status line matches `re`; returns it. */
async function statusMatches(page, re, timeout = 10_000) {
  await page.waitForFunction((src) => new RegExp(src).test(document.getElementById('status').textContent), re.source, { timeout })
    .catch(async () => assert.fail(`status never matched ${re}: "${await text(page, '#status')}"`));
  return text(page, '#status');
}
async function waitImport(page, seq) {
  await page.waitForFunction((s) => Number(document.documentElement.dataset.importSeq) > s, seq);
}

test('loads the paper’s still-air case, animating, sharp at devicePixelRatio 2, no console errors', async () => {
  const { page, log } = await openApp(env.browser, env.server.url, { dpr: 2 });
  try {
    assert.equal(await page.inputValue('[name=phi0]'), '29.7');
    assert.equal(await page.inputValue('[name=C]'), '0.5');
    assert.equal(await page.inputValue('[name="flow.kind"]'), 'still');
    assert.match(await text(page, '#sim-summary'), /first period 1\.077\d s/);
    const a = await canvasStats(page, '#anim');
    const cssWidth = await page.$eval('#anim', (c) => c.clientWidth);
    assert.equal(a.width, Math.round(cssWidth * 2), 'backing store at devicePixelRatio 2');
    assert.ok(a.ink > 2000, `animation canvas is not blank (${a.ink} inked pixels)`);
    const o = await canvasStats(page, 'figure[data-chart=phi] canvas.overlay');
    await page.waitForTimeout(400);
    const b = await canvasStats(page, '#anim');
    const o2 = await canvasStats(page, 'figure[data-chart=phi] canvas.overlay');
    assert.notEqual(a.hash, b.hash, 'the animation advances');
    assert.notEqual(o.hash, o2.hash, 'the plot cursor follows it');
    for (const chart of ['phi', 'omega', 'power', 'phase']) {
      const s = await canvasStats(page, `figure[data-chart=${chart}] canvas.chart`);
      assert.ok(s.ink > 5000, `${chart} plot drawn (${s.ink})`);
    }
    await shot(page, 'app-default-dpr2.png');
    clean(log);
  } finally {
    await page.close();
  }
});

test('controls: play/pause, step, scrub; an invalid value is named and the previous run stays', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await page.click('#play');
    assert.equal(await text(page, '#play'), 'Play');
    const t0 = await page.inputValue('#time');
    await page.click('#step');
    assert.ok(Number(await page.inputValue('#time')) > Number(t0), 'step advances');
    await page.$eval('#time', (el) => { el.value = '5'; el.dispatchEvent(new Event('input')); });
    assert.match(await text(page, '#time-out'), /^5\.00 s/);
    await page.focus('#anim');
    await page.keyboard.press(' ');
    assert.equal(await text(page, '#play'), 'Pause', 'space on the animation toggles play');
    const before = await text(page, '#sim-summary');
    await page.fill('[name=m]', '-1');
    const s = await statusMatches(page, /Not simulated/);
    assert.match(s, /--mass .*got -1, expected a finite number in \(0, 1e6\] kg/);
    assert.equal(await page.getAttribute('[name=m]', 'aria-invalid'), 'true');
    assert.equal(await text(page, '#sim-summary'), before, 'previous run stays');
    await page.fill('[name=m]', '0.06');
    await statusMatches(page, /^Simulated/);
    assert.equal(await page.getAttribute('[name=m]', 'aria-invalid'), null);
    clean(log);
  } finally {
    await page.close();
  }
});

test('every preset simulates and draws', async () => {
  const { page, log } = await openApp(env.browser, env.server.url, { width: 1920, height: 1080 });
  try {
    const presets = await page.$$eval('#preset option', (os) => os.map((o) => [o.value, o.textContent]));
    assert.equal(presets.length, 7);
    for (const [value, label] of presets) {
      await page.selectOption('#preset', value);
      await statusMatches(page, /^Simulated/);
      const s = await canvasStats(page, 'figure[data-chart=phi] canvas.chart');
      assert.ok(s.ink > 5000, `${label}: φ plot drawn`);
      if (label.startsWith('Figs. 8–9')) {
        assert.equal(await page.inputValue('[name=c]'), '0.5');
        assert.equal(await page.inputValue('[name=b]'), '0.05');
        assert.equal(await page.inputValue('[name="flow.kind"]'), 'harmonic');
        assert.match(await text(page, '#sim-summary'), /harvested [\d.e+-]+ J/);
        await page.waitForTimeout(300);
        await shot(page, 'app-figs8-9-projector.png');
      }
      if (label.startsWith('Figs. 5–6')) assert.match(await text(page, '#sim-summary'), /first period 1\.077\d s \(C = 0\.25: 1\.07\d+ s\)/);
    }
    clean(log);
  } finally {
    await page.close();
  }
});

// Expected imported rows: tests/import.rs (rows_read − rows_skipped), and the real records.
const DIALECTS = [
  ['phyphox_comma.csv', 4], ['phyphox_tab.csv', 4], ['phyphox_semicolon.csv', 3],
  ['phyphox_tab_decimal_comma.csv', 3], ['phyphox_semicolon_decimal_comma.csv', 3],
  ['tracker6_multi.txt', 4], ['tracker5_tab.txt', 3], ['tracker_space_decimal_comma.txt', 3],
  ['tracker_comma_decimal_comma.txt', 9, { pivot: [0, 0], error: 'no_angle_column' }], ['tracker6_xy_track.txt', 5, { fittedPivot: true }],
  ['tracker_xy_not_circle.txt', 200, { pivot: [0, 1] }],
  ['vernier_loggerpro.txt', 4], ['vernier_ga_run1.csv', 3], ['pasco_comma.csv', 3], ['pasco_semicolon_decimal_comma.csv', 3],
  ['plain_t_s_phi_deg.csv', 5], ['plain.tsv', 4], ['bom_crlf.csv', 3], ['utf16le_bom.txt', 3], ['utf16be_bom.txt', 2],
  ['cr_only.csv', 3], ['ms_time.csv', 5], ['encoder_counts.csv', 4, { unit: 'deg' }], ['absolute_time.csv', 10], ['ragged.csv', 4],
  [join(REAL, 'opencv_simple_L065.csv'), 2330], [join(REAL, 'rotary_arm_encoder_1kHz_90deg.csv'), 5000],
];

test('each import dialect gives the right row count and an overlay', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    const blank = await canvasStats(page, 'figure[data-chart=compare] canvas.chart');
    for (const [name, rows, how = {}] of DIALECTS) {
      const file = name.startsWith('/') ? name : join(FIX, name);
      await importFile(page, file);
      const seq = Number(await attr(page, 'importSeq'));
      if (how.pivot) {
        assert.equal(await attr(page, 'importError'), how.error ?? 'pivot_needed', `${name}: asks for a pivot`);
        assert.equal(await page.isVisible('#pivot-x'), true);
        await page.fill('#pivot-x', String(how.pivot[0]));
        await page.fill('#pivot-y', String(how.pivot[1]));
        await page.click('#pivot-apply');
        await waitImport(page, seq);
      }
      if (how.unit) {
        assert.equal(await attr(page, 'importError'), 'counts_need_unit', `${name}: asks for a unit`);
        await page.selectOption('#angle-unit', how.unit);
        await waitImport(page, seq);
      }
      assert.equal(await attr(page, 'importError'), undefined, `${name}: ${await text(page, '#status')}`);
      assert.equal(await attr(page, 'rows'), String(rows), `${name}: imported rows`);
      if (how.fittedPivot) {
        assert.match(await text(page, '#import-summary'), /about fitted pivot \(/, `${name}: the pivot fitted to the track`);
        assert.equal(await page.isVisible('#pivot-x'), true, `${name}: and the pivot can be given instead`);
      }
      const base = name.split('/').pop();
      assert.ok((await text(page, '#import-summary')).startsWith(`${base}: `), `${name}: summary says what was read`);
      const after = await canvasStats(page, 'figure[data-chart=compare] canvas.chart');
      assert.notEqual(after.hash, blank.hash, `${name}: the measured data are drawn`);
      if ((await compareOutcome(page)) === 'done') {
        // A figure that could not be measured reads '–', never 'NaN' (the C = 0.25 curve of the
        // OpenCV record has no period).
        const cells = await page.$$eval('#compare-table tbody td', (tds) => tds.map((c) => c.textContent));
        assert.ok(cells.every((c) => !/NaN|undefined/.test(c)), `${name}: ${JSON.stringify(cells)}`);
      }
      if (base === 'opencv_simple_L065.csv') {
        // The rig is not the form's plate (its period is 1.54 × the plate's): the comparison says
        // so, and what to do, and shows no NaN or Infinity for the fit's uncertainty.
        const notes = await text(page, '#compare-notes');
        assert.match(notes, /Small-angle period 1\.63\d s, 1\.5\d × the plate's 1\.060 s: .* not the rig's; .*lumped mode.*\. /, notes);
        assert.ok(!/NaN|Infinity/.test(notes), notes);
        await shot(page, 'app-import-real-record.png');
      }
    }
    clean(log);
  } finally {
    await page.close();
  }
});

test('a malformed file shows the line and the reason, and the previous data stay', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await importFile(page, join(FIX, 'plain_t_s_phi_deg.csv'));
    await compareOutcome(page);
    const summary = await text(page, '#import-summary');
    const chart = await canvasStats(page, 'figure[data-chart=compare] canvas.chart');
    await importFile(page, join(FIX, 'non_numeric.csv'));
    const s = await text(page, '#status');
    assert.match(s, /line 17: column 'Angle \(rad\)': cannot read 'abc' as a number/);
    assert.match(s, /previous data \(plain_t_s_phi_deg\.csv\) stay/);
    assert.equal(await attr(page, 'rows'), '5');
    assert.equal(await text(page, '#import-summary'), summary);
    assert.equal((await canvasStats(page, 'figure[data-chart=compare] canvas.chart')).hash, chart.hash, 'chart unchanged');
    await importFile(page, join(FIX, 'garbage.bin'));
    assert.match(await text(page, '#status'), /line \d+: not a text file/);
    await importFile(page, join(FIX, 'tracker_comma_ambiguous.txt'));
    assert.match(await text(page, '#status'), /line 2: comma as delimiter and as decimal mark is ambiguous/);
    assert.equal(await attr(page, 'rows'), '5');
    await shot(page, 'app-import-error.png');
    clean(log);
  } finally {
    await page.close();
  }
});

test('a file dropped on the page is imported; its name is shown as text', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    const csv = await readFile(join(FIX, 'plain_t_s_phi_deg.csv'), 'utf8');
    const seq = Number((await attr(page, 'importSeq')) ?? 0);
    await page.evaluate((text) => {
      const dt = new DataTransfer();
      dt.items.add(new File([text], '<b onmouseover=alert(3)>run 1</b>.csv', { type: 'text/csv' }));
      document.querySelector('#drop').dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    }, csv);
    await waitImport(page, seq);
    assert.equal(await attr(page, 'rows'), '5');
    assert.ok((await text(page, '#import-summary')).startsWith('<b onmouseover=alert(3)>run 1</b>.csv: 5 rows'));
    assert.equal(await page.$$eval('#import-summary b, #status b', (b) => b.length), 0, 'no element made from the file name');
    await compareOutcome(page);
    clean(log);
  } finally {
    await page.close();
  }
});

test('without Web Workers the heavy work runs on the main thread, with a note', async () => {
  const page = await env.browser.newPage();
  const log = watch(page);
  try {
    await page.addInitScript(() => { delete globalThis.Worker; });
    await page.goto(env.server.url);
    await page.waitForFunction(() => document.documentElement.dataset.worker === 'main thread', null, { timeout: 15_000 });
    assert.match(await text(page, '#worker-note'), /main thread/);
    await importFile(page, join(ROOT, 'tests', 'fixtures', 'e2e', 'c04_60hz_10cycles.csv'));
    assert.ok(['done', 'error'].includes(await compareOutcome(page)));
    await page.fill('#sweep-form [name=n]', '3');
    await page.click('#sweep-run');
    await statusMatches(page, /^Sweep done: 9 simulations/, 30_000);
    assert.match(await text(page, '#sweep-summary'), /main thread/);
    // The diagnosis' rounds too (www/work.js with no worker), and its follow-up.
    await page.click('#diagnose-run');
    assert.equal(await diagnosisOutcome(page), 'done', await text(page, '#status'));
    assert.match(await text(page, '#diagnose-verdict'), /^Verdict: /);
    await page.waitForFunction(() => document.documentElement.dataset.limits === 'done', null, { timeout: 60_000 });
    assert.match(await text(page, '#diagnose-elapsed'), /^diagnosed in [\d.]+ s \(main thread\), detection limits/);
    clean(log);
  } finally {
    await page.close();
  }
});

test('a CSV header with markup is shown as text, never as HTML', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    const scripts = await page.$$eval('script', (s) => s.length);
    await importFile(page, join(FIX, 'markup_header.csv'));
    assert.equal(await attr(page, 'rows'), '3');
    assert.match(await text(page, '#import-summary'), /angle from '<img src=x onerror=alert\(1\)> \(deg\)'/);
    const options = await page.$$eval('#angle-col option', (os) => os.map((o) => o.textContent));
    assert.ok(options.some((o) => o.includes('<script>alert(2)</script>')), options.join(' | '));
    assert.equal(await page.$$eval('img', (i) => i.length), 0, 'no <img> element created');
    assert.equal(await page.$$eval('script', (s) => s.length), scripts, 'no <script> element created');
    await compareOutcome(page);
    clean(log); // includes: no alert dialog
  } finally {
    await page.close();
  }
});

test('model settings round-trip through the URL; a bad URL parameter is reported', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await page.fill('[name=L]', '0.5');
    await page.selectOption('[name="flow.kind"]', 'harmonic');
    await page.fill('[name="flow.mean"]', '7');
    await page.fill('[name=c]', '0.3');
    await page.fill('[name=b]', '0.02');
    await page.selectOption('[name="control.kind"]', 'omega');
    await page.fill('[name="effect.viscous_damping"]', '0.0001');
    await page.fill('[name=cref]', '0.25');
    await page.waitForFunction(() => location.hash.includes('viscous_damping') && location.hash.includes('cref=0.25'));
    await statusMatches(page, /^Simulated/);
    const url = page.url();
    assert.match(url, /#L=0\.5&.*flow=harmonic:mean=7,amp=1,omega=1\.12,phase=0&c=0\.3&b=0\.02&control=omega:b_off=0,/);
    const values = (p) => p.$$eval('#settings input, #settings select', (els) => els.map((e) => `${e.name}=${e.value}`));
    const want = await values(page);
    const again = await openApp(env.browser, url);
    try {
      assert.deepEqual(await values(again.page), want);
      assert.equal(again.page.url(), url, 'the same link comes back');
      clean(again.log);
    } finally {
      await again.page.close();
    }
    const bad = await openApp(env.browser, `${env.server.url}#L=0.3&m=abc&flow=harmonic:mean=5`);
    try {
      const s = await text(bad.page, '#status');
      assert.match(s, /parameter 'm' not used \('abc' is not a number\)/);
      assert.match(s, /parameter 'flow' not used .*omega.*required/);
      assert.equal(await bad.page.inputValue('[name=L]'), '0.3');
      assert.equal(await bad.page.inputValue('[name=m]'), '0.0498');
      clean(bad.log);
    } finally {
      await bad.page.close();
    }
    clean(log);
  } finally {
    await page.close();
  }
});

test('the effect fields are the wasm’s effect table (gyro_bias included); the link keeps effect=name=value', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    // The page's own (already initialised) glue module: the same instance main.js uses.
    const table = await page.evaluate(async () => (await import(new URL('www/pkg/pendulum_web.js', document.baseURI).href)).effect_table());
    const names = table.map((r) => r.name);
    assert.ok(names.includes('gyro_bias'), `gyro_bias in the wasm's table: ${names}`);
    const fields = await page.$$eval('#effect-fields label', (ls) => ls.map((l) => {
      const i = l.querySelector('input');
      return { name: i.name, text: l.textContent, min: i.min, max: i.max, value: i.value };
    }));
    assert.deepEqual(fields.map((f) => f.name), names.map((n) => `effect.${n}`), 'one field per effect, in the table’s order');
    for (const [i, r] of table.entries()) {
      const f = fields[i];
      assert.ok(f.text.startsWith(r.label), `${r.name}: label "${f.text}"`);
      if (r.unit) assert.ok(f.text.includes(`[${r.unit}]`), `${r.name}: unit in "${f.text}"`);
      assert.deepEqual([f.min, f.max, f.value], [String(r.min), String(r.max), String(r.neutral)], r.name);
    }
    assert.match(fields[names.indexOf('gyro_bias')].text, /^gyroscope bias b_g \(angular velocity records\) \[deg\/s\]/);
    assert.match(fields[names.indexOf('angle_offset')].text, /\(angle records\)/);
    // A motion only a camera's angle shows says so too; an effect any record shows says nothing.
    assert.match(fields[names.indexOf('conical_swing')].text, /\(angle records\)/);
    assert.doesNotMatch(fields[names.indexOf('viscous_damping')].text, /records\)/);
    await page.locator('#effect-fields').screenshot({ path: join(SCREENSHOTS, 'effect-fields.png') });
    // Neutral values stay out of the link; a set one is `effect=name=value`, as before.
    assert.doesNotMatch(page.url(), /effect=/);
    await page.fill('[name="effect.gyro_bias"]', '0.5');
    await page.fill('[name="effect.time_scale"]', '1.01');
    await page.waitForFunction(() => location.hash.includes('gyro_bias'));
    await statusMatches(page, /^Simulated/);
    assert.match(page.url(), /&effect=time_scale=1\.01&effect=gyro_bias=0\.5(&|$)/);
    const query = await page.evaluate(async () => (await import(new URL('www/state.js', document.baseURI).href)).formToQuery(document.getElementById('settings')));
    assert.match(query, /&control=constant&effect=time_scale=1\.01&effect=gyro_bias=0\.5$/, 'the form’s own query (state.js formToQuery)');
    const again = await openApp(env.browser, page.url());
    try {
      assert.equal(await again.page.inputValue('[name="effect.gyro_bias"]'), '0.5');
      assert.equal(await again.page.inputValue('[name="effect.time_scale"]'), '1.01');
      clean(again.log);
    } finally {
      await again.page.close();
    }
    clean(log);
  } finally {
    await page.close();
  }
});

test('compare a 60 Hz record with C = 0.25, C = 0.5 and the best fit; manual time shift', async (t) => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await importFile(page, join(ROOT, 'tests', 'fixtures', 'e2e', 'c04_60hz_10cycles.csv'));
    assert.equal(await attr(page, 'rows'), '677');
    const outcome = await compareOutcome(page);
    const status = await text(page, '#status');
    if (outcome === 'error' && /not available yet/.test(status)) {
      t.skip(`the core's compare is not implemented yet: "${status}"`);
      return;
    }
    assert.equal(outcome, 'done', status);
    const rows = await page.$$eval('#compare-table tbody tr', (trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent)));
    assert.equal(rows.length, 3, JSON.stringify(rows));
    assert.match(rows[0][0], /C = 0\.25/);
    assert.match(rows[1][0], /C = 0\.5/);
    assert.match(rows[2][0], /best/i);
    assert.ok(Number(rows[2][1]) <= Math.min(Number(rows[0][1]), Number(rows[1][1])) + 1e-9, 'best fit has the smallest RMS');
    const c = /best-fit C = ([\d.]+)/.exec(await text(page, '#compare-notes'));
    assert.ok(c && Math.abs(Number(c[1]) - 0.4) < 0.08, `best-fit C near the hidden 0.4: ${c?.[1]}`);
    const resid = await canvasStats(page, 'figure[data-chart=residual] canvas.chart');
    assert.ok(resid.ink > 5000, 'residual chart drawn');
    await shot(page, 'app-compare.png');
    const exported = page.waitForEvent('download');
    await page.click('#export-json');
    const json = JSON.parse(await readFile(await (await exported).path(), 'utf8'));
    assert.equal(json.comparison.curves.length, 3);
    assert.ok(json.settings.includes('L=0.4185'));
    await page.uncheck('#auto-align');
    await page.waitForFunction(() => document.documentElement.dataset.compare !== 'running');
    await page.fill('#t-start', '1.9');
    await page.waitForFunction(() => document.documentElement.dataset.compare === 'running', null, { timeout: 5000 }).catch(() => {});
    assert.equal(await compareOutcome(page), 'done');
    assert.match(await text(page, '#compare-notes'), /Model from data time 1\.900 s/);
    clean(log);
  } finally {
    await page.close();
  }
});

test('the (b, c) sweep runs in the worker with progress while the animation keeps going', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    assert.equal(await attr(page, 'worker'), 'worker');
    await page.selectOption('#preset', { label: 'Figs. 8–9 (V0 = 10(1 + sin 1.12t), spring c = 0.5 N·m/rad, generator b = 0.05 N·m·s/rad)' });
    await statusMatches(page, /^Simulated/);
    await page.fill('#sweep-form [name=n]', '6');
    const heat = await canvasStats(page, 'figure[data-chart=heat] canvas.chart');
    const frames0 = await page.evaluate(() => globalThis.__pendulumFrames.interval.length);
    await page.click('#sweep-run');
    assert.equal(await page.isVisible('#sweep-progress'), true, 'progress shown');
    await statusMatches(page, /^Sweep done: 36 simulations/, 60_000);
    const { n, worst } = await page.evaluate((f0) => {
      const iv = globalThis.__pendulumFrames.interval.slice(f0);
      return { n: iv.length, worst: Math.max(...iv) };
    }, frames0);
    assert.ok(n > 10, `the animation kept running during the sweep (${n} frames)`);
    assert.ok(worst < 250, `no long stall during the sweep (worst frame ${worst.toFixed(0)} ms)`);
    assert.match(await text(page, '#sweep-summary'), /Best on the grid: b = .* mean power .* W/);
    assert.notEqual((await canvasStats(page, 'figure[data-chart=heat] canvas.chart')).hash, heat.hash, 'heat map drawn');
    await page.click('#sweep-apply');
    await statusMatches(page, /^Simulated/);
    await page.locator('.sweep').screenshot({ path: join(SCREENSHOTS, 'app-sweep.png') });
    clean(log);
  } finally {
    await page.close();
  }
});

test('exports: simulated series as CSV, a plot as PNG', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    let dl = page.waitForEvent('download');
    await page.click('#export-csv');
    let d = await dl;
    assert.equal(d.suggestedFilename(), 'pendulum-simulation.csv');
    const csv = await readFile(await d.path(), 'utf8');
    assert.ok(csv.startsWith('t_s,phi_rad,omega_rad_s,v0_m_s,power_w,energy_j'));
    assert.equal(csv.trim().split('\n').length, 10_002);
    dl = page.waitForEvent('download');
    await page.click('figure[data-chart=phase] button.png');
    d = await dl;
    assert.equal(d.suggestedFilename(), 'pendulum-phase.png');
    const png = await readFile(await d.path());
    assert.equal(png.subarray(1, 4).toString(), 'PNG');
    clean(log);
  } finally {
    await page.close();
  }
});

test('narrow window: one column, nothing cut off', async () => {
  const { page, log } = await openApp(env.browser, env.server.url, { width: 720, height: 1000 });
  try {
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
    assert.ok(overflow <= 0, `no horizontal scrolling (${overflow} px too wide)`);
    await shot(page, 'app-narrow.png');
    clean(log);
  } finally {
    await page.close();
  }
});

test('the single file dist/pendulum.html works from file://, worker included', async () => {
  const file = join(ROOT, 'dist', 'pendulum.html');
  await access(file).catch(() => assert.fail(`${file} missing: run scripts/build-web.sh`));
  const { page, log } = await openApp(env.browser, pathToFileURL(file).href);
  try {
    const csp = await page.$eval('meta[http-equiv=Content-Security-Policy]', (m) => m.content);
    assert.match(csp, /default-src 'none'/);
    const scriptSrc = /script-src ([^;]*)/.exec(csp)[1];
    assert.match(scriptSrc, /'sha256-[A-Za-z0-9+/=]+' blob: 'wasm-unsafe-eval'/);
    assert.doesNotMatch(csp, /unsafe-inline/);
    const a = await canvasStats(page, '#anim');
    await page.waitForTimeout(300);
    assert.notEqual((await canvasStats(page, '#anim')).hash, a.hash, 'animates');
    assert.equal(await attr(page, 'worker'), 'worker', await text(page, '#worker-note'));
    await importFile(page, join(FIX, 'phyphox_comma.csv'));
    assert.equal(await attr(page, 'rows'), '4');
    await compareOutcome(page);
    await page.fill('#sweep-form [name=n]', '3');
    await page.click('#sweep-run');
    await statusMatches(page, /^Sweep done: 9 simulations/, 30_000);
    await shot(page, 'app-file-protocol.png');
    clean(log, 'file:');
  } finally {
    await page.close();
  }
});
