// End-to-end tests of the diagnosis panel and the mystery measurement (run by scripts/test.sh
// after scripts/build-web.sh):  node --test tests/e2e/
//
// Fixture: tests/fixtures/e2e/blind_seed7_case8.csv, written by the core's blind generator,
//   pendulum blind --seed 7 --case 8 --write-csv tests/fixtures/e2e/blind_seed7_case8.csv
// which prints its truth and geometry on stderr:
//   case 8: truth background_draft = 3.333809936389244e-1; geometry --length 0.5078863061967263
//   --width 0.09406188904707516 --mass 0.1442096720223303
// (a random plate in air with a steady draft of 0.33 m/s, ~150 Hz, 1669 samples).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { ROOT, SCREENSHOTS, openApp, canvasStats, importFile, compareOutcome, diagnosisOutcome, assertClean, text, attr, sharedApp } from './helpers.mjs';

const FIXTURE = join(ROOT, 'tests', 'fixtures', 'e2e', 'blind_seed7_case8.csv');
const TRUTH = { effect: 'background_draft', L: '0.50789', B: '0.094062', m: '0.14421' };
const env = sharedApp();

const clean = (log) => assertClean(log, env.origin);
const rowsOf = (page) => page.$$eval('#diagnose-table tbody tr', (trs) => trs.map((tr) => ({
  effect: tr.dataset.effect,
  cells: [...tr.children].map((c) => c.textContent),
  checked: tr.querySelector('input[type=checkbox]').checked,
  status: tr.dataset.status,
})));
const lossRows = (page) => page.$$eval('#loss-table tbody tr', (trs) => trs.map((tr) => ({
  term: tr.dataset.term, dominant: tr.classList.contains('dominant'), cells: [...tr.children].map((c) => c.textContent),
})));
/** Watches #diagnose-progress from now on; returns a function telling whether it was shown. */
async function watchProgress(page) {
  await page.evaluate(() => {
    globalThis.__progressShown = false;
    const bar = document.getElementById('diagnose-progress');
    new MutationObserver(() => { if (!bar.hidden) globalThis.__progressShown = true; }).observe(bar, { attributes: true });
  });
  return () => page.evaluate(() => globalThis.__progressShown);
}

test('diagnosis of a hidden-effect record: the verdict names the truth, 7 ranked physical effects, overlays toggle, export', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    const csp = await page.$eval('meta[http-equiv=Content-Security-Policy]', (m) => m.content);
    assert.match(csp, /style-src 'self';/);
    assert.doesNotMatch(csp, /unsafe-hashes|unsafe-inline/, 'no inline-style exceptions left');
    assert.equal(await page.isDisabled('#diagnose-run'), true, 'nothing to diagnose before an import');
    for (const [k, v] of [['L', TRUTH.L], ['B', TRUTH.B], ['m', TRUTH.m]]) await page.fill(`[name=${k}]`, v);
    await page.waitForFunction(() => /^Simulated/.test(document.getElementById('status').textContent) && location.hash.includes('L=0.50789'));
    await importFile(page, FIXTURE);
    assert.equal(await attr(page, 'rows'), '1669');
    assert.equal(await compareOutcome(page), 'done');
    const fit0 = await canvasStats(page, 'figure[data-chart=diag-fit] canvas.chart');
    const shown = await watchProgress(page);
    await page.click('#diagnose-run');
    assert.equal(await diagnosisOutcome(page), 'done', await text(page, '#status'));
    assert.equal(await shown(), true, 'a progress bar while the worker diagnoses');
    assert.equal(await page.isHidden('#diagnose-progress'), true, 'and gone afterwards');

    const verdict = await text(page, '#diagnose-verdict');
    assert.match(verdict, /^Verdict: background_draft explains the gap \(P = [\d.]+\): RMS [\d.]+° → [\d.]+° \(\d+ % smaller/, verdict);
    assert.match(await text(page, '#diagnose-gap'), /^Where the gap lies: /);
    assert.match(await text(page, '#diagnose-damping'), /^Damping-law evidence: /);
    assert.match(await text(page, '#diagnose-baseline'), /C = .* ± .*RMS/);
    assert.match(await text(page, '#diagnose-check'), /^Baseline check: .*phase locked/);
    assert.match(await text(page, '#diagnose-release'), /^Release: /);
    assert.match(await text(page, '#diagnose-confidence'), /^Confidence: (high|moderate|low) \(probability that the verdict is right: [\d.]+, recalibrated from a posterior of [\d.]+\)/);
    const rows = await rowsOf(page);
    assert.equal(rows.length, 7, JSON.stringify(rows));
    assert.equal(rows[0].effect, TRUTH.effect, 'ranked first');
    assert.match(rows[0].cells[2], /^V_d = 0\.3\d+ ± 0\.0\d+ m\/s$/, `parameter with uncertainty and unit: ${rows[0].cells[2]}`);
    assert.deepEqual(rows.map((r) => r.checked), [true, false, false, false, false, false, false], 'the verdict’s effect overlaid at first');
    for (const r of rows) {
      assert.match(r.cells[3], /^\d+\.\d{3}$/, `RMS of ${r.effect}`);
      assert.match(r.cells[4], /^−?\d+\.\d$/, `ΔBIC of ${r.effect}`);
      assert.match(r.cells[5], /^(\d+\.\d{3}|–)$/, `forecast of ${r.effect}`);
      assert.match(r.cells[6], /^(typical|unusual|impossible|nested|phase lost)./, `magnitude of ${r.effect}`);
      assert.equal(r.status, r.cells[6].match(/^(typical|unusual|impossible|nested|phase lost)/)[1]);
      assert.match(r.cells[7], /^\d\.\d{3}$/, `probability of ${r.effect}`);
    }
    assert.equal(new Set(rows.map((r) => r.effect)).size, 7);

    // How sure: ranked probability bars (the verdict first, widths falling) and the limits table,
    // one row per effect the verdict does not name, each with an SI number and its words. The
    // limits come after the verdict, from a second worker job.
    assert.equal(await page.isVisible('#diagnose-sure'), true);
    await page.waitForFunction(() => ['done', 'error'].includes(document.documentElement.dataset.limits), null, { timeout: 30000 });
    assert.equal(await attr(page, 'limits'), 'done');
    assert.match(await text(page, '#diagnose-elapsed'), /^diagnosed in [\d.]+ s \((2 workers|worker)\), detection limits in [\d.]+ s$/);
    const bars = await page.$$eval('#prob-bars li', (ls) => ls.map((l) => ({
      name: l.dataset.hypothesis, width: l.querySelector('.bar').getBoundingClientRect().width, value: l.querySelector('.value').textContent })));
    assert.ok(bars.length >= 3, JSON.stringify(bars));
    assert.equal(bars[0].name, TRUTH.effect, 'the most probable hypothesis first');
    for (let i = 1; i < bars.length; i++) assert.ok(bars[i].width <= bars[i - 1].width + 0.5, `ranked: ${JSON.stringify(bars)}`);
    for (const b of bars) assert.match(b.value, /^(\d+\.\d %|< 0\.1 %)$/, b.value);
    // The verdict's class in bold (the report's in_class): what it marks adds up to the verdict's
    // P (to the bars' rounding), and the core's evidence line under the bars says so.
    const marked = await page.$$eval('#prob-bars li.in-class .value', (vs) => vs.map((v) => parseFloat(v.textContent) || 0));
    const p = Number(verdict.match(/\(P = ([\d.]+)\)/)[1]);
    assert.ok(marked.length >= 1 && Math.abs(marked.reduce((a, b) => a + b, 0) - 100 * p) < 0.1 * marked.length + 0.1, `class bars ${marked} against P = ${p}`);
    assert.equal(await page.$eval('#prob-bars li', (l) => l.classList.contains('in-class')), true, 'the verdict leads its class');
    assert.match(await text(page, '#diagnose-evidence'), new RegExp(`^How sure: the verdict's class.* has a posterior of [\\d.]+, recalibrated to ${p.toFixed(3)} on records whose physics the library lacks; P\\(none\\) = [\\d.]+; \\d+ hypotheses fitted`));
    const limits = await page.$$eval('#limits-table tbody tr', (rs) => rs.map((r) => [...r.cells].map((c) => c.textContent)));
    assert.equal(limits.length, 8, `every candidate but the verdict's: ${JSON.stringify(limits)}`);
    assert.ok(!limits.some((l) => l[0] === TRUTH.effect));
    for (const l of limits) {
      // Two significant digits, a power of ten below 0.01 (the core's report: "1.3·10⁻⁵ N·m"), – for none.
      assert.match(l[1], /^(\d\.?\d*(·10[⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)?( \S+)?|–)$/, `limit of ${l[0]}: ${l[1]}`);
      assert.match(l[2], /^(no .+ above .+ \(.+\)|.+: .+)/, `words of ${l[0]}: ${l[2]}`);
    }
    await page.locator('#diagnose-sure').screenshot({ path: join(SCREENSHOTS, 'diagnose-how-sure.png') });

    const fit1 = await canvasStats(page, 'figure[data-chart=diag-fit] canvas.chart');
    const res1 = await canvasStats(page, 'figure[data-chart=diag-residual] canvas.chart');
    const gap = await canvasStats(page, 'figure[data-chart=diag-gap] canvas.chart');
    assert.notEqual(fit1.hash, fit0.hash, 'fit chart drawn');
    assert.ok(gap.ink > 3000 && res1.ink > 3000, `gap map (${gap.ink}) and residuals (${res1.ink}) drawn`);
    await page.locator('.diagnose').screenshot({ path: join(SCREENSHOTS, 'diagnose-panel.png') });

    // Toggle another effect on: both charts change; off again: back to the same pixels.
    await page.check(`#diagnose-table tr[data-effect=${rows[1].effect}] input[type=checkbox]`);
    const fit2 = await canvasStats(page, 'figure[data-chart=diag-fit] canvas.chart');
    const res2 = await canvasStats(page, 'figure[data-chart=diag-residual] canvas.chart');
    assert.notEqual(fit2.hash, fit1.hash, 'overlay added to the fit chart');
    assert.notEqual(res2.hash, res1.hash, 'and its residual');
    await page.uncheck(`#diagnose-table tr[data-effect=${TRUTH.effect}] input[type=checkbox]`);
    await page.uncheck(`#diagnose-table tr[data-effect=${rows[1].effect}] input[type=checkbox]`);
    const fit3 = await canvasStats(page, 'figure[data-chart=diag-fit] canvas.chart');
    assert.notEqual(fit3.hash, fit1.hash, 'no overlay: only data and the paper’s model');
    await page.check(`#diagnose-table tr[data-effect=${TRUTH.effect}] input[type=checkbox]`);
    assert.equal((await canvasStats(page, 'figure[data-chart=diag-fit] canvas.chart')).hash, fit1.hash, 'toggling back restores the chart');
    assert.equal((await canvasStats(page, 'figure[data-chart=diag-residual] canvas.chart')).hash, res1.hash);

    // Export: the core's diagnosis as JSON.
    const dl = page.waitForEvent('download');
    await page.click('#export-diagnosis');
    const d = await dl;
    assert.equal(d.suggestedFilename(), 'pendulum-diagnosis.json');
    const json = JSON.parse(await readFile(await d.path(), 'utf8'));
    assert.equal(json.diagnosis.verdict.effect, TRUTH.effect);
    assert.equal(json.diagnosis.effects.length, 7);
    assert.equal(json.diagnosis.limits.length, 8, 'the exported JSON holds the limits computed after the verdict');
    assert.ok(json.diagnosis.baseline.rms_deg > json.diagnosis.verdict.rms_deg);
    assert.equal(json.measurement, 'blind_seed7_case8.csv');
    assert.ok(json.settings.includes('L=0.50789'), json.settings);

    // A narrow window: one column, the table scrolls inside its box, nothing else overflows.
    await page.setViewportSize({ width: 720, height: 1000 });
    await page.waitForTimeout(300);
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
    assert.ok(overflow <= 0, `no horizontal scrolling (${overflow} px too wide)`);
    await page.locator('.diagnose').screenshot({ path: join(SCREENSHOTS, 'diagnose-narrow.png') });
    await page.setViewportSize({ width: 1440, height: 900 });

    // A settings change marks the diagnosis as stale; a new import clears it.
    await page.fill('[name=B]', '0.095');
    await page.waitForFunction(() => document.getElementById('diagnose-stale').textContent.includes('changed'));
    await importFile(page, join(ROOT, 'tests', 'fixtures', 'e2e', 'c04_60hz_10cycles.csv'));
    assert.equal(await page.isHidden('#diagnose-verdict'), true);
    assert.equal((await rowsOf(page)).length, 0);
    clean(log);
  } finally {
    await page.close();
  }
});

test('lumped mode on a measured string pendulum: four physical candidates (a conical swing among them), the sensor offset on its own line', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await importFile(page, join(ROOT, 'data', 'realdata', 'opencv_simple_L065.csv'));
    await compareOutcome(page);
    await page.check('#diagnose-lumped');
    await page.click('#diagnose-run');
    assert.equal(await diagnosisOutcome(page), 'done', await text(page, '#status'));
    const rows = await rowsOf(page);
    assert.deepEqual(rows.map((r) => r.effect).sort(), ['conical_swing', 'coulomb_friction', 'hinge_stiffness', 'viscous_damping']);
    assert.match(await text(page, '#diagnose-baseline'), /lumped .* ω_n = 3\.84\d+ ± /);
    assert.match(await text(page, '#diagnose-verdict'), /^Verdict: /);
    assert.match(await text(page, '#diagnose-sensor'), /^Sensor \(fitted in every hypothesis, not physics\): sensor zero off by 0\.\d+°/);
    assert.match(await text(page, '#diagnose-notes'), /lumped mode/);
    clean(log);
  } finally {
    await page.close();
  }
});

// The page shares a diagnosis' jobs between two workers (www/work.js, pendulum::diagnose::Diagnoser).
// Its exported diagnosis must be, to the bit, the one a single wasm instance gives: here the page's
// main thread, the same www/work.js with no worker, on the same file.
test('a diagnosis shared between two workers is the one a single instance gives, to the bit', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await page.waitForFunction(() => document.documentElement.dataset.helper, null, { timeout: 15_000 });
    const cores = await page.evaluate(() => navigator.hardwareConcurrency);
    assert.equal(await attr(page, 'helper'), cores >= 2 ? 'worker' : 'none', `a second worker where there are two cores (${cores})`);
    const file = join(ROOT, 'data', 'realdata', 'rotary_arm_encoder_1kHz_63deg.csv');
    await importFile(page, file);
    await compareOutcome(page);
    await page.check('#diagnose-lumped');
    await page.click('#diagnose-run');
    assert.equal(await diagnosisOutcome(page), 'done', await text(page, '#status'));
    assert.match(await text(page, '#diagnose-elapsed'), cores >= 2 ? /^diagnosed in [\d.]+ s \(2 workers\)/ : /^diagnosed in [\d.]+ s \(worker\)/);
    await page.waitForFunction(() => document.documentElement.dataset.limits === 'done', null, { timeout: 60_000 });
    const dl = page.waitForEvent('download');
    await page.click('#export-diagnosis');
    const shared = JSON.parse(await readFile(await (await dl).path(), 'utf8')).diagnosis;
    const bytes = [...await readFile(file)];
    // The page's own Work, never started: its jobs run on this (the main) thread, one at a time.
    const single = await page.evaluate(async (bytes) => {
      const { Work } = await import('./www/work.js');
      const alone = new Work(null, null);
      const r = await alone.diagnose({ bytes: new Uint8Array(bytes), choice: {}, query: location.hash.slice(1), lumped: true, tStart: null, ruleOut: [] });
      const f = await alone.run('followUp', {});
      const d = { ...r.diagnosis, import: r.import };
      d.limits = f.limits;
      d.verdict.advice = f.advice;
      d.simulations += f.simulations;
      return JSON.stringify({ workers: r.workers, d });
    }, bytes);
    assert.ok(shared.limits.length > 0 && shared.simulations > 500, `${shared.limits.length} limits, ${shared.simulations} simulations`);
    const one = JSON.parse(single);
    assert.equal(one.workers, 1);
    assert.equal(JSON.stringify(shared), JSON.stringify(one.d), 'the two-worker diagnosis differs from the single instance’s');
    clean(log);
  } finally {
    await page.close();
  }
});

// tests/fixtures/e2e/lost_track_100hz.csv: `pendulum simulate --t-end 20 --dt-out 0.01` (the paper's
// plate from 29.7°) with φ replaced from t = 9 s by a tracker that follows something else
// (0.7 rad + a wiggle), and a deterministic 0.05° of noise.
test('a record whose track is lost: the diagnosis cuts it there and says so in its notes', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await importFile(page, join(ROOT, 'tests', 'fixtures', 'e2e', 'lost_track_100hz.csv'));
    await compareOutcome(page);
    await page.check('#diagnose-lumped');
    await page.click('#diagnose-run');
    assert.equal(await diagnosisOutcome(page), 'done', await text(page, '#status'));
    assert.match(await text(page, '#diagnose-notes'), /the free decay ends at t = 9\.000 s: the angle jumps by 45\.\d° .* the track is lost; the 11\.0 s after it are cut/);
    assert.match(await text(page, '#diagnose-verdict'), /^Verdict: none/);
    await page.locator('#diagnose-notes').screenshot({ path: join(SCREENSHOTS, 'diagnose-end-cut.png') });
    clean(log);
  } finally {
    await page.close();
  }
});

test('mystery measurement: generate, guess, reveal the diagnosis and the truth', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    const L0 = await page.inputValue('[name=L]');
    // The page draws the series and the case from crypto.getRandomValues; pin them here (series 7,
    // case 3: a hinge spring) so the test is the same every run.
    await page.evaluate(() => {
      const real = crypto.getRandomValues.bind(crypto);
      crypto.getRandomValues = (a) => (a instanceof Uint32Array && a.length === 2 ? Object.assign(a, [7, 3]) : real(a));
    });
    await page.click('#mystery-new');
    assert.equal(await attr(page, 'mystery'), 'open');
    assert.equal(await compareOutcome(page), 'done', await text(page, '#status'));
    assert.notEqual(await page.inputValue('[name=L]'), L0, 'the mystery plate is in the model form');
    assert.match(await text(page, '#import-summary'), /^mystery measurement: [\d,]+ rows/);
    assert.equal(await page.isDisabled('#diagnose-run'), true, 'no peeking before the guess');
    assert.equal(await page.isDisabled('#mystery-reveal'), true, 'reveal needs a guess');
    const guesses = await page.$$eval('#mystery-guess option', (os) => os.map((o) => o.value));
    assert.deepEqual(guesses, ['', 'none', 'viscous_damping', 'coulomb_friction', 'hinge_stiffness', 'added_inertia', 'angle_offset', 'time_scale', 'pivot_offset', 'background_draft', 'zero_drift']);
    await page.selectOption('#mystery-guess', 'hinge_stiffness');
    await page.click('#mystery-reveal');
    assert.equal(await diagnosisOutcome(page), 'done', await text(page, '#status'));
    await page.waitForFunction(() => document.documentElement.dataset.mystery === 'revealed');
    const result = await text(page, '#mystery-result');
    assert.match(result, /^The hidden effect was (none: no hidden effect|[a-z_]+: .+ = .+)\. Your guess, hinge_stiffness, was (right|wrong)\. The diagnoser said .+: (right|wrong)\.$/, result);
    assert.match(result, /^The hidden effect was hinge_stiffness: k_h = [\d.]+·10⁻³ N·m\/rad\. Your guess, hinge_stiffness, was right\./, result);
    const verdict = await text(page, '#diagnose-verdict');
    assert.match(verdict, /^Verdict: ([a-z_]+( together with [a-z_]+)? (probably )?explains? the gap|something beyond the paper's model is at work)/);
    assert.match(result, /The diagnoser said .*hinge_stiffness.*: right\.$/, 'the verdict (or its tied set) names the truth');
    assert.match(await page.getAttribute('#mystery-result', 'class'), /\bright\b/);
    // Was its probability honest: the stated probability, the outcome, what it gave the truth.
    assert.match(await text(page, '#mystery-honesty'), /^How sure it was: [\d.]+ % that its verdict was right, and it was right.* It gave the truth, hinge_stiffness, a probability of [\d.]+ %\. One case cannot prove/);
    assert.match(await text(page, '#mystery-conditions'), /^Case 3 of series 7: C = [\d.]+, released from −?[\d.]+°, \d+ Hz, noise [\d.]+°/);
    assert.equal((await rowsOf(page)).length, 7, 'the seven physical candidates (the sensor terms are fitted in each)');
    assert.equal(await page.isDisabled('#diagnose-run'), false, 'after the reveal the panel is free again');
    await page.locator('.diagnose').screenshot({ path: join(SCREENSHOTS, 'diagnose-mystery.png') });
    // Importing a file of one's own leaves the mystery mode.
    await importFile(page, FIXTURE);
    assert.equal(await page.isHidden('#mystery'), true);
    clean(log);
  } finally {
    await page.close();
  }
});

// Twins and their advice: classic series 1, case 3 hides a hinge that the record cannot tell from
// a clock error and a pivot offset (`pendulum blind --seed 1` lists its twins); a larger release
// is expected to separate them.
test('a tie comes with the experiment that would settle it, after the verdict', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await page.evaluate(() => {
      const real = crypto.getRandomValues.bind(crypto);
      crypto.getRandomValues = (a) => (a instanceof Uint32Array && a.length === 2 ? Object.assign(a, [1, 3]) : real(a));
    });
    await page.click('#mystery-new');
    assert.equal(await compareOutcome(page), 'done', await text(page, '#status'));
    await page.selectOption('#mystery-guess', 'hinge_stiffness');
    await page.click('#mystery-reveal');
    assert.equal(await diagnosisOutcome(page), 'done', await text(page, '#status'));
    await page.waitForFunction(() => ['done', 'error'].includes(document.documentElement.dataset.limits), null, { timeout: 60000 });
    assert.equal(await attr(page, 'limits'), 'done');
    assert.match(await text(page, '#diagnose-verdict'), /the record cannot tell it from/, 'a verdict with twins');
    assert.equal(await page.isVisible('#diagnose-advice'), true, 'the advice is shown for twins');
    const caption = await text(page, '#advice-caption');
    assert.match(caption, /^To tell the twins apart: a release from \d+° would separate hinge_stiffness from .+ by ΔBIC ≈ \d+/, caption);
    const items = await page.$$eval('#advice-list li', (ls) => ls.map((l) => ({ kind: l.dataset.experiment, text: l.textContent })));
    assert.ok(items.length >= 3, JSON.stringify(items));
    assert.equal(items[0].kind, 'larger_release');
    const dbic = items.map((i) => Number(i.text.match(/ΔBIC ≈ (-?\d+)/)[1]));
    for (let i = 1; i < dbic.length; i++) assert.ok(dbic[i] <= dbic[i - 1], `best first: ${JSON.stringify(items)}`);
    assert.match(await text(page, '#limits-table caption'), /^What this record rules out: the smallest magnitude/, 'the caption follows the limits');
    assert.match(await text(page, '#diagnose-elapsed'), /detection limits and advice in/);
    await page.locator('#diagnose-advice').screenshot({ path: join(SCREENSHOTS, 'diagnose-advice.png') });
    clean(log);
  } finally {
    await page.close();
  }
});

// The raw export of a rotary-arm encoder (tests/fixtures/import/raw/, MIT, see SOURCES.md there):
// a settings header (sample_rate 1000) over one angle column, opened with no choices.
test('a raw rotary-arm export: imported as saved, diagnosed in lumped mode: coulomb_friction, the loss budget names it dominant', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await importFile(page, join(ROOT, 'tests', 'fixtures', 'import', 'raw', 'rotary_arm_pendulum_free_swing_data_03.txt'));
    assert.equal(await attr(page, 'importError'), undefined, await text(page, '#import-error'));
    assert.equal(await attr(page, 'rows'), '5000');
    assert.match(await text(page, '#import-summary'), /5,000 rows, time from the sample rate 1000 Hz/);
    assert.equal(await compareOutcome(page), 'done', await text(page, '#status'));
    await page.check('#diagnose-lumped');
    await page.click('#diagnose-run');
    assert.equal(await diagnosisOutcome(page), 'done', await text(page, '#status'));
    await page.locator('.diagnose').screenshot({ path: join(SCREENSHOTS, 'diagnose-rotary-arm-lumped.png') });
    const verdict = await text(page, '#diagnose-verdict');
    assert.match(verdict, /^Verdict: coulomb_friction( together with [a-z_]+)? (probably )?explains? the gap/, verdict);
    assert.match(await text(page, '#diagnose-check'), /^Baseline check: phase locked/);
    assert.match(await text(page, '#diagnose-confidence'), /^Confidence: (high|moderate|low) \(probability that the verdict is right: [\d.]+, recalibrated from a posterior of [\d.]+\)/);
    assert.equal(await page.isVisible('#loss-table'), true, 'the loss budget is shown');
    // The fit's name in the core's words: the verdict's effects' labels, never a JSON name.
    const lossCaption = await text(page, '#loss-table caption');
    assert.match(lossCaption, /\(fit: pivot friction τ_f( \+ [^)]+)?\); dominant: coulomb friction/, lossCaption);
    assert.doesNotMatch(lossCaption, /[a-z]{3,}_[a-z]{3,}/, 'no JSON name (coulomb_friction) in the caption');
    const loss = await lossRows(page);
    const dominant = loss.filter((r) => r.dominant);
    assert.deepEqual(dominant.map((r) => r.term), ['coulomb_friction'], JSON.stringify(loss));
    for (const r of loss) {
      assert.match(r.cells[1], /^\d+\.\d{3}$/, `model loss of ${r.term}`);
      assert.match(r.cells[2], /^(–|−?[\d.]+ ± [\d.]+|\(.+\)·10.+)$/, `regression of ${r.term}: ${r.cells[2]}`);
      assert.match(r.cells[3], /^\d+$/, `share of ${r.term}`);
      assert.match(r.cells[4], /= .+ (1\/rad|N·m|N·m·s\/rad)$/, `SI value and unit of ${r.term}: ${r.cells[4]}`);
      assert.match(r.cells[5], /^(yes|no)$/);
    }
    const rows = await rowsOf(page);
    assert.equal(rows.length, 4, 'the four physical lumped candidates (the sensor terms are fitted in each)');
    assert.ok(rows.every((r) => ['typical', 'unusual', 'impossible', 'nested', 'phase lost'].includes(r.status)), JSON.stringify(rows));
    // Its owner knows the arm is rigid: ruled out, the conical swing is neither fitted nor
    // weighed, a note says so, and the verdict's probability rises (0.865 → 0.89 natively).
    const offered = await page.$$eval('#diagnose-rule-out input[data-rule-out]', (b) => b.map((x) => x.dataset.ruleOut));
    assert.deepEqual(offered.filter((n) => ['viscous_damping', 'coulomb_friction', 'hinge_stiffness', 'conical_swing'].includes(n)).sort(),
      ['conical_swing', 'coulomb_friction', 'hinge_stiffness', 'viscous_damping'], `the lumped candidates are offered: ${offered}`);
    const pOf = (s) => Number(s.match(/probability that the verdict is right: ([\d.]+)/)[1]);
    const before = pOf(await text(page, '#diagnose-confidence'));
    await page.check('#diagnose-rule-out input[data-rule-out="conical_swing"]');
    await page.click('#diagnose-run');
    assert.equal(await diagnosisOutcome(page), 'done', await text(page, '#status'));
    const rigid = await rowsOf(page);
    assert.deepEqual(rigid.map((r) => r.effect).sort(), rows.map((r) => r.effect).filter((e) => e !== 'conical_swing').sort(), JSON.stringify(rigid));
    assert.match(await text(page, '#diagnose-notes'), /ruled out by the settings \(the rig cannot have them\): conical_swing/);
    assert.match(await text(page, '#diagnose-verdict'), /^Verdict: coulomb_friction/);
    const after = pOf(await text(page, '#diagnose-confidence'));
    assert.ok(after > before, `ruling out the conical swing raises P: ${before} → ${after}`);
    await page.locator('.diagnose').screenshot({ path: join(SCREENSHOTS, 'diagnose-rotary-arm-rule-out.png') });
    clean(log);
  } finally {
    await page.close();
  }
});

// tests/fixtures/e2e/period_jump_100hz.csv (make-period-jump.mjs): a cosine whose period jumps
// from 1.0 s to 1.4 s half-way: no model holds its phase. That drift is the gap, not a reason to
// refuse: the record is diagnosed, the check says where the phase is lost, nothing is NaN.
test('a record no model can follow: diagnosed, the phase drift reported, no NaN', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await importFile(page, join(ROOT, 'tests', 'fixtures', 'e2e', 'period_jump_100hz.csv'));
    assert.equal(await attr(page, 'rows'), '3001');
    await compareOutcome(page);
    await page.click('#diagnose-run');
    assert.equal(await diagnosisOutcome(page), 'done', await text(page, '#status'));
    await page.locator('.diagnose').screenshot({ path: join(SCREENSHOTS, 'diagnose-phase-drift.png') });
    const verdict = await text(page, '#diagnose-verdict');
    assert.match(verdict, /^Verdict: /, verdict);
    assert.doesNotMatch(verdict, /no diagnosis/i);
    assert.match(await text(page, '#diagnose-check'), /phase lost/);
    assert.match(await text(page, '#diagnose-notes'), /the baseline does not hold the phase/);
    assert.ok((await rowsOf(page)).length > 0, 'every hypothesis is weighed');
    assert.match(await text(page, '#diagnose-confidence'), /^Confidence: (high|moderate|low)/);
    // Each bar is one hypothesis' own probability: together they are at most 100 %.
    const shown = await page.$$eval('#prob-bars li .value', (vs) => vs.map((v) => v.textContent));
    const total = shown.map((v) => (v.startsWith('<') ? 0 : Number(v.replace(' %', '')))).reduce((a, b) => a + b, 0);
    assert.ok(shown.length >= 3 && total <= 100.5, `bars ${JSON.stringify(shown)} sum to ${total} %`);
    const panel = await text(page, '.diagnose');
    assert.doesNotMatch(panel, /NaN|undefined|null/, 'no NaN, undefined or null on screen');
    clean(log);
  } finally {
    await page.close();
  }
});
