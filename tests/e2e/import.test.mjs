// End-to-end tests of the page's import choices (run by scripts/test.sh after
// scripts/build-web.sh):  node --test tests/e2e/
// The time-unit picker (the CLI's --time-unit) and angular-velocity-only records.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { ROOT, SCREENSHOTS, openApp, importFile, compareOutcome, diagnosisOutcome, assertClean, text, attr, sharedApp } from './helpers.mjs';

const FIX = join(ROOT, 'tests', 'fixtures', 'import');
const env = sharedApp();

/** Picks `value` in the select `sel` and waits for the re-import it starts. */
async function pick(page, sel, value) {
  const seq = await page.evaluate(() => Number(document.documentElement.dataset.importSeq ?? 0));
  await page.selectOption(sel, value);
  await page.waitForFunction((s) => Number(document.documentElement.dataset.importSeq ?? 0) > s, seq);
}

test('every import choice of the CLI is on the page', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await importFile(page, join(FIX, 'plain_t_s_phi_deg.csv'));
    for (const sel of ['#time-col', '#angle-col', '#angle-unit', '#time-unit']) assert.equal(await page.isVisible(sel), true, `${sel} shown`);
    assert.deepEqual(await page.$$eval('#time-unit option', (os) => os.map((o) => o.value)), ['auto', 's', 'ms', 'us']);
    assert.deepEqual(await page.$$eval('#angle-unit option', (os) => os.map((o) => o.value)), ['auto', 'deg', 'rad']);
    // --pivot X,Y: offered for an (x, y) track.
    await importFile(page, join(FIX, 'tracker_xy_not_circle.txt'));
    assert.equal(await attr(page, 'importError'), 'pivot_needed');
    assert.equal(await page.isVisible('#pivot-x'), true);
    assert.equal(await page.isVisible('#pivot-y'), true);
    assertClean(log, env.origin);
  } finally {
    await page.close();
  }
});

test('the time-unit picker changes how integer µs stamps are read', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await importFile(page, join(FIX, 'integer_us_no_header.csv'));
    assert.equal(await attr(page, 'rows'), '1000');
    assert.match(await text(page, '#import-summary'), /time from 'column 1' in µs/);
    const tUs = Number(await attr(page, 'tLast'));
    assert.ok(tUs > 4 && tUs < 6, `read as µs: the record lasts about 5 s (${tUs} s)`);
    assert.equal(await compareOutcome(page), 'done');
    await pick(page, '#time-unit', 'ms');
    assert.match(await text(page, '#import-summary'), /time from 'column 1' in ms/);
    const tMs = Number(await attr(page, 'tLast'));
    assert.ok(Math.abs(tMs / tUs - 1000) < 1e-6, `read as ms: 1000 times longer (${tMs} s)`);
    await pick(page, '#time-unit', 'auto');
    assert.equal(Number(await attr(page, 'tLast')), tUs, 'back to the importer’s own guess');
    await page.locator('.compare').screenshot({ path: join(SCREENSHOTS, 'import-time-unit.png') });
    assertClean(log, env.origin);
  } finally {
    await page.close();
  }
});

test('an angular-velocity-only record imports, is not compared, and is diagnosed on its rate', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await importFile(page, join(FIX, 'phyphox_gyroscope_swing.csv'));
    assert.equal(await attr(page, 'importError'), undefined, await text(page, '#import-error'));
    assert.match(await text(page, '#import-summary'), /angular velocity from '.+' in rad\/s \(no angle\)/);
    const limit = await text(page, '#import-limit');
    assert.match(limit, /^Imported, not compared: this record holds angular velocity only .*Diagnose fits/, limit);
    assert.equal(await page.isVisible('#import-limit'), true);
    assert.equal(await attr(page, 'compare'), 'unsupported');
    assert.doesNotMatch(await text(page, '#status'), /0 samples/);
    assert.match(await text(page, '#status'), /angular velocity only: press Diagnose/);
    assert.equal(await page.isChecked('#diagnose-lumped'), true, 'a phone is no plate: lumped');
    const offered = await page.$$eval('#diagnose-rule-out input[data-rule-out]', (b) => b.map((x) => x.dataset.ruleOut));
    assert.ok(offered.includes('gyro_bias') && !offered.includes('angle_offset') && !offered.includes('conical_swing'), `a gyroscope's candidates to rule out: ${offered}`);
    assert.equal(await page.isDisabled('#diagnose-run'), false, 'the rate can be diagnosed');
    await page.click('#diagnose-run');
    assert.equal(await diagnosisOutcome(page), 'done', await text(page, '#status'));
    const baseline = await text(page, '#diagnose-baseline');
    assert.match(baseline, /RMS [0-9.]+°\/s/, baseline);
    assert.match(await text(page, '#diagnose-verdict'), /°\/s/);
    assert.equal(await text(page, '#diagnose-table thead th:nth-child(4)'), 'RMS [°/s]');
    await page.locator('.compare').screenshot({ path: join(SCREENSHOTS, 'import-angular-velocity-only.png') });
    await page.locator('.diagnose').screenshot({ path: join(SCREENSHOTS, 'diagnose-angular-velocity.png') });
    // An angle record afterwards clears the message and compares again.
    await importFile(page, join(ROOT, 'tests', 'fixtures', 'e2e', 'c04_60hz_10cycles.csv'));
    assert.equal(await text(page, '#import-limit'), '');
    assert.equal(await compareOutcome(page), 'done');
    assert.equal(await page.isDisabled('#diagnose-run'), false);
    assertClean(log, env.origin);
  } finally {
    await page.close();
  }
});
