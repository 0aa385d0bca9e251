// The lumped diagnosis of every measured record in data/realdata/ in the page's Web Worker, in
// headless Chromium (needs scripts/build-web.sh first):
//   node tests/e2e/perf-realdata.mjs [runs=3]
// For each record: import (as the page does), tick "lumped", press Diagnose `runs` times; the
// time in the workers (www/work.js's diagnose, from the first diagnosis_begin to diagnosis_finish:
// import, pendulum::diagnose with forecasts, its rounds shared between two workers, the view) and
// click → verdict on screen, and click → detection limits on screen (a second worker job). Prints a Markdown table (copied into docs/web.md) with the gzipped
// wasm size and writes out/perf-realdata.json.
import { mkdir, readdir, readFile, writeFile } from 'node:fs/promises';
import { execFileSync } from 'node:child_process';
import { loadavg, cpus } from 'node:os';
import { join } from 'node:path';
import { ROOT, startServer, launchBrowser, openApp, importFile, compareOutcome, diagnosisOutcome } from './helpers.mjs';

const runs = Number(process.argv[2] ?? 3);
const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2; };
const REAL = join(ROOT, 'data', 'realdata');
const files = (await readdir(REAL)).filter((f) => f.endsWith('.csv')).sort();

const server = await startServer();
const browser = await launchBrowser();
const out = { date: new Date().toISOString(), chromium: browser.version(), cpus: cpus().length, runs, loadavg_before: loadavg(), records: [] };
for (const name of files) {
  const { page } = await openApp(browser, server.url);
  await importFile(page, join(REAL, name));
  await compareOutcome(page);
  await page.check('#diagnose-lumped');
  const worker = [], total = [], limits = [];
  let error = null;
  for (let i = 0; i < runs; i++) {
    const t0 = Date.now();
    await page.click('#diagnose-run');
    if (await diagnosisOutcome(page, 300_000) !== 'done') { error = await page.textContent('#status'); break; }
    total.push(Date.now() - t0);
    worker.push(await page.evaluate(() => globalThis.__pendulumDiagnoseMs));
    // The detection limits follow in a second worker job; the next run waits for them.
    await page.waitForFunction(() => ['done', 'error'].includes(document.documentElement.dataset.limits), null, { timeout: 300_000 });
    limits.push(Date.now() - t0);
  }
  const rows = Number(await page.evaluate(() => document.documentElement.dataset.rows));
  const verdict = (await page.textContent('#diagnose-verdict')).replace(/^Verdict: /, '');
  out.records.push({ name, rows, error, worker_ms: worker, click_to_verdict_ms: total, click_to_limits_ms: limits, verdict });
  await page.close();
}
const wasm = await readFile(join(ROOT, 'www', 'pkg', 'pendulum_web_bg.wasm'));
// GNU gzip -9, as scripts/build-web.sh measures the budget (zlib's level 9 differs by ~2 %).
const gz = execFileSync('gzip', ['-9c', join(ROOT, 'www', 'pkg', 'pendulum_web_bg.wasm')], { maxBuffer: 1 << 26 }).length;
out.wasm_bytes = { raw: wasm.length, gzip9: gz };
out.loadavg_after = loadavg();
await browser.close();
await server.close();
await mkdir(join(ROOT, 'out'), { recursive: true });
await writeFile(join(ROOT, 'out', 'perf-realdata.json'), JSON.stringify(out, null, 2));

const s = (ms) => (ms / 1000).toFixed(2);
const lines = [
  `Chromium ${out.chromium}, headless, ${out.cpus} CPUs, load average ${out.loadavg_before[0].toFixed(1)} before / ${out.loadavg_after[0].toFixed(1)} after, ${out.date.slice(0, 10)}; \`node tests/e2e/perf-realdata.mjs ${runs}\``,
  '',
  '| record | rows | in the workers, median s | max s | click → verdict, median s | click → limits, median s | verdict |',
  '|---|---|---|---|---|---|---|',
  ...out.records.map((r) => (r.error
    ? `| ${r.name} | ${r.rows} | ${r.error} | | | | |`
    : `| ${r.name} | ${r.rows} | ${s(median(r.worker_ms))} | ${s(Math.max(...r.worker_ms))} | ${s(median(r.click_to_verdict_ms))} | ${s(median(r.click_to_limits_ms))} | ${r.verdict.split(':')[0]} |`)),
  '',
  `- wasm: ${(out.wasm_bytes.raw / 1024).toFixed(1)} KiB, ${out.wasm_bytes.gzip9} bytes = ${(out.wasm_bytes.gzip9 / 1024).toFixed(1)} KiB gzipped (gzip -9; budget 300 KB = 300000 bytes)`,
];
console.log(lines.join('\n'));
