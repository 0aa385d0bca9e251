// Browser timing of the page in headless Chromium (needs scripts/build-web.sh first):
//   node tests/e2e/perf.mjs [seconds=10] [loads=7] [compares=7] [diagnoses=7]
// Prints a Markdown table (copied into docs/web.md) and writes out/perf.json.
// - time to interactive: navigation start → the page's `data-ready` (wasm loaded, first run
//   simulated, all charts drawn), over fresh page loads;
// - frame times with all plots live: intervals between animation frames and the work done in each
//   (plate, cursor overlays), over `seconds` s, at devicePixelRatio 2, for two presets;
// - compare of a 10-cycle 60 Hz record (tests/fixtures/e2e/c04_60hz_10cycles.csv) against
//   C = 0.25, C = 0.5 and the best fit: time inside the worker, and import → table on screen;
// - full diagnosis of the same record (pendulum::diagnose with forecasts: baseline, the paper's two
//   C, gap map, nine effects refitted, forecasts): time inside the worker, and click → verdict on
//   screen;
// - simulate + draw times as the page reports them, and the wasm size.
import { mkdir, readFile, writeFile } from 'node:fs/promises';
import { gzipSync } from 'node:zlib';
import { loadavg, cpus } from 'node:os';
import { join } from 'node:path';
import { ROOT, startServer, launchBrowser, openApp, importFile, compareOutcome, diagnosisOutcome } from './helpers.mjs';

const [seconds = 10, loads = 7, compares = 7, diagnoses = 7] = process.argv.slice(2).map(Number);
const q = (xs, p) => {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.max(0, Math.ceil(p * s.length) - 1))];
};
const stats = (xs) => ({ n: xs.length, median: q(xs, 0.5), p95: q(xs, 0.95), max: Math.max(...xs) });
const f1 = (x) => x.toFixed(1);
const f2 = (x) => x.toFixed(2);

const server = await startServer();
const browser = await launchBrowser();
const out = { date: new Date().toISOString(), chromium: browser.version(), seconds, cpus: cpus().length, loadavg_before: loadavg() };

// ---- time to interactive ---------------------------------------------------------------------
const tti = [];
for (let i = 0; i < loads; i++) {
  const { page } = await openApp(browser, server.url);
  tti.push(await page.evaluate(() => globalThis.__pendulumReadyAt));
  await page.close();
}
out.time_to_interactive_ms = stats(tti);

// ---- frame times -----------------------------------------------------------------------------
out.frames = {};
for (const [name, preset] of [['still air (default)', ''], ['Figs. 8–9', 'flow=harmonic:mean=10,amp=1,omega=1.12,phase=0&c=0.5&b=0.05&t_end=30']]) {
  const { page } = await openApp(browser, `${server.url}#${preset}`, { width: 1440, height: 900, dpr: 2 });
  await page.waitForTimeout(1000);
  await page.evaluate(() => { globalThis.__pendulumFrames.interval.length = 0; globalThis.__pendulumFrames.work.length = 0; });
  await page.waitForTimeout(seconds * 1000);
  const f = await page.evaluate(() => ({ interval: [...globalThis.__pendulumFrames.interval], work: [...globalThis.__pendulumFrames.work] }));
  out.frames[name] = { interval_ms: stats(f.interval), work_ms: stats(f.work), dropped: f.interval.filter((x) => x > 25).length };
  const status = await page.textContent('#status');
  const m = /in (\d+) ms; plots drawn in (\d+) ms/.exec(status);
  out.frames[name].simulate_ms = m ? Number(m[1]) : null;
  out.frames[name].draw_all_plots_ms = m ? Number(m[2]) : null;
  await page.close();
}

// ---- compare ---------------------------------------------------------------------------------
{
  const { page } = await openApp(browser, server.url);
  const file = join(ROOT, 'tests', 'fixtures', 'e2e', 'c04_60hz_10cycles.csv');
  const worker = [], total = [];
  for (let i = 0; i < compares; i++) {
    const t0 = Date.now();
    await importFile(page, file);
    const outcome = await compareOutcome(page);
    if (outcome !== 'done') { out.compare = { error: await page.textContent('#status') }; break; }
    total.push(Date.now() - t0);
    worker.push(await page.evaluate(() => globalThis.__pendulumCompareMs));
  }
  if (!out.compare) {
    out.compare = { worker_ms: stats(worker), import_to_table_ms: stats(total), notes: await page.textContent('#compare-notes') };
  }
  await page.close();
}

// ---- diagnosis -------------------------------------------------------------------------------
{
  const { page } = await openApp(browser, server.url);
  await importFile(page, join(ROOT, 'tests', 'fixtures', 'e2e', 'c04_60hz_10cycles.csv'));
  await compareOutcome(page);
  const worker = [], total = [];
  for (let i = 0; i < diagnoses; i++) {
    const t0 = Date.now();
    await page.click('#diagnose-run');
    const outcome = await diagnosisOutcome(page);
    if (outcome !== 'done') { out.diagnose = { error: await page.textContent('#status') }; break; }
    total.push(Date.now() - t0);
    worker.push(await page.evaluate(() => globalThis.__pendulumDiagnoseMs));
  }
  if (!out.diagnose) out.diagnose = { worker_ms: stats(worker), click_to_verdict_ms: stats(total), verdict: await page.textContent('#diagnose-verdict') };
  await page.close();
}

const wasm = await readFile(join(ROOT, 'www', 'pkg', 'pendulum_web_bg.wasm'));
out.wasm_kib = { raw: wasm.length / 1024, gzip9: gzipSync(wasm, { level: 9 }).length / 1024 };
out.loadavg_after = loadavg();
await browser.close();
await server.close();

await mkdir(join(ROOT, 'out'), { recursive: true });
await writeFile(join(ROOT, 'out', 'perf.json'), JSON.stringify(out, null, 2));

const row = (what, s, target = '') => `| ${what} | ${f2(s.median)} | ${f2(s.p95)} | ${f1(s.max)} | ${s.n} | ${target} |`;
const lines = [
  `Chromium ${out.chromium}, headless, ${out.cpus} CPUs, load average ${out.loadavg_before[0].toFixed(1)} before / ${out.loadavg_after[0].toFixed(1)} after, ${out.date.slice(0, 10)}; \`node tests/e2e/perf.mjs ${seconds} ${loads} ${compares} ${diagnoses}\``,
  '',
  '| measurement | median ms | p95 ms | max ms | n | target |',
  '|---|---|---|---|---|---|',
  row('time to interactive (navigation → data-ready)', out.time_to_interactive_ms, '< 1000'),
];
for (const [name, f] of Object.entries(out.frames)) {
  lines.push(row(`work per frame (plate + cursors), ${name}, ${seconds} s, all plots live, dpr 2`, f.work_ms, 'p95 < 16.7'));
  lines.push(row(`interval between frames, ${name}`, f.interval_ms, '60 Hz: 16.67'));
}
if (out.compare.worker_ms) {
  lines.push(row('compare 10-cycle 60 Hz record, C = 0.25 / 0.5 / best fit (in the worker)', out.compare.worker_ms, '< 200'));
  lines.push(row('import → comparison table on screen', out.compare.import_to_table_ms));
} else {
  lines.push(`| compare | ${out.compare.error} | | | | |`);
}
if (out.diagnose.worker_ms) {
  lines.push(row('diagnose the same record: baseline, C = 0.25 / 0.5, gap map, 9 effects, forecasts (in the worker)', out.diagnose.worker_ms, '< 1000'));
  lines.push(row('click “Diagnose” → verdict and table on screen', out.diagnose.click_to_verdict_ms));
} else {
  lines.push(`| diagnose | ${out.diagnose.error} | | | | |`);
}
lines.push('');
for (const [name, f] of Object.entries(out.frames)) {
  lines.push(`- ${name}: ${f.dropped} of ${f.interval_ms.n} intervals over 25 ms (a dropped frame); simulate ${f.simulate_ms} ms, draw the four charts ${f.draw_all_plots_ms} ms (as the page reports)`);
}
lines.push(`- wasm: ${f1(out.wasm_kib.raw)} KiB, ${f1(out.wasm_kib.gzip9)} KiB gzipped`);
console.log(lines.join('\n'));
