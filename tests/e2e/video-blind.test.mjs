// The blind video set in the page (issue 15, "Proof"): cases 0–7 of the classic blind series
// (seed 5: `none` and seven effects, each hidden at the series' own random strength on a random
// plate in air) rendered by the core as 30 fps videos at 640 × 360 from their true models (the
// bob held still 0.4 s before the release), encoded as H.264 in the page and muxed into MP4s.
// Each is dropped on a fresh page told only the plate's geometry, the bob clicked, tracked and
// diagnosed; the exported diagnosis is then scored against the hidden effect, which the test
// reads only after the verdict is out. The same rule as the core's blind series: right when the
// verdict names the truth (as its effect, partner, twin or a sensor term), or is `none` for none.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { ROOT, openApp, text, attr, sharedApp, diagnosisOutcome, compareOutcome, assertClean } from './helpers.mjs';
import { buildMux, makeSynthetic, drop, parse, videoState, clickFrame } from './video-helpers.mjs';

const env = sharedApp();

/** Whether the exported verdict names `truth` (the rule of `Verdict::names`). */
function names(verdict, truth) {
  if (truth === 'none') return verdict.effect === 'none';
  return verdict.effect === truth || verdict.combined_with === truth || (verdict.ambiguous_with ?? []).includes(truth)
    || (verdict.sensor ?? []).some((s) => s.effect === truth);
}

test('the blind video set: 8 videos from the blind series, tracked and diagnosed in the page, scored after the verdict', async () => {
  await buildMux();
  const maker = await openApp(env.browser, env.server.url);
  const results = [];
  try {
    for (const index of (process.env.BLIND_CASES ?? '0,1,2,3,4,5,6,7').split(',').map(Number)) {
      const o = { name: `blind-${index}.mp4`, container: 'mp4', codec: 'avc', codecString: 'avc1.640028', bitrate: 3e6, width: 640, height: 360, fps: 30, blind: { seed: 5, index, heldS: 0.4 }, timeShift: 0.4 };
      const v = await makeSynthetic(maker.page, o);
      const { page, log } = await openApp(env.browser, env.server.url);
      try {
        const [L, B, m] = v.geometry;
        for (const [k, x] of [['L', L], ['B', B], ['m', m]]) await page.fill(`[name=${k}]`, String(x));
        await page.waitForFunction(() => /^Simulated/.test(document.getElementById('status').textContent));
        await drop(page, o.name, v.buffer);
        assert.equal(await videoState(page, ['opened', 'unreadable', 'failed']), 'opened', await text(page, '#video-error'));
        const truth = parse(v.truth);
        await clickFrame(page, truth[0].x_px, truth[0].y_px);
        const seq = Number(await attr(page, 'importSeq') ?? 0);
        await page.click('#video-track');
        assert.equal(await videoState(page, ['tracked', 'failed'], 120_000), 'tracked', await text(page, '#video-error'));
        assert.equal(await attr(page, 'videoLost'), '0', `case ${index}: no frame lost`);
        await page.waitForFunction((s) => Number(document.documentElement.dataset.importSeq ?? 0) > s, seq);
        await compareOutcome(page);
        // The track as exported, kept for a look afterwards (pendulum diagnose out/e2e/blind-N-track.csv).
        const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#video-export')]);
        await dl.saveAs(join(ROOT, 'out', 'e2e', `blind-${index}-track.csv`));
        await page.click('#diagnose-run');
        assert.equal(await diagnosisOutcome(page, 120_000), 'done', await text(page, '#status'));
        const [d] = await Promise.all([page.waitForEvent('download'), page.click('#export-diagnosis')]);
        const verdict = JSON.parse(await readFile(await d.path(), 'utf8')).diagnosis.verdict;
        // Only now is the hidden effect looked at.
        results.push({ index, truth: v.hidden, verdict: verdict.effect, sensor: (verdict.sensor ?? []).map((x) => x.effect), p: verdict.probability, right: names(verdict, v.hidden) });
        assertClean(log, env.origin);
      } finally {
        await page.close();
      }
    }
  } finally {
    await maker.page.close();
  }
  for (const r of results) console.log(`# case ${r.index}: truth ${r.truth} → verdict ${r.verdict}${r.sensor.length ? ` + sensor ${r.sensor.join(', ')}` : ''} (P ${r.p.toFixed(3)}) ${r.right ? 'right' : 'WRONG'}`);
  const right = results.filter((r) => r.right).length;
  console.log(`# blind videos in the page: ${right} of ${results.length} right`);
  assert.ok(right >= 6, `at least 6 of the 8 blind videos diagnosed right: ${right}`);
});
