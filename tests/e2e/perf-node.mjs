// The page's diagnosis (diagnose_record, as the worker calls it: import, lumped diagnosis with
// forecasts, the view) of every record in data/realdata/, run in Node on the page's own wasm —
// no browser, so one wasm instance serves every run and two builds can be interleaved:
//   node tests/e2e/perf-node.mjs [runs=5] [--only RECORD.csv] [pkg-dir ...]   (default pkg-dir: www/pkg)
// e.g. `node tests/e2e/perf-node.mjs 5 /tmp/old/www/pkg www/pkg` (each build made by
// scripts/build-web.sh). Per record and build: the median and every run, ms. The first run of an
// instance includes V8's compile and tier-up of the wasm; the median of 5 is past it. A record's
// first diagnosis in a fresh instance (what a user who drops one file sees): `--only` it, runs 1,
// one build, in a new process each time. A CPU profile of a
// build with its function names: `wasm-bindgen --target web --out-dir DIR
// target/wasm32-unknown-unknown/wasm/pendulum_web.wasm` (before wasm-opt), then
// `node --cpu-prof tests/e2e/perf-node.mjs 1 DIR`.
import { readFileSync, readdirSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { loadavg } from 'node:os';
import { ROOT } from './helpers.mjs';

const args = process.argv.slice(3);
const runs = Number(process.argv[2] ?? 5);
const at = args.indexOf('--only');
const only = at >= 0 ? args.splice(at, 2)[1] : null;
const dirs = (args.length ? args : [join(ROOT, 'www', 'pkg')]).map((d) => resolve(d));
const builds = [];
for (const dir of dirs) {
  const mod = await import(join(dir, 'pendulum_web.js'));
  mod.initSync({ module: readFileSync(join(dir, 'pendulum_web_bg.wasm')) });
  builds.push({ dir, mod });
}
const REAL = join(ROOT, 'data', 'realdata');
const median = (xs) => [...xs].sort((a, b) => a - b)[xs.length >> 1];
console.log(`load average ${loadavg()[0].toFixed(1)}; ${runs} runs per record and build, interleaved`);
for (const name of readdirSync(REAL).filter((f) => f.endsWith('.csv') && (!only || f === only)).sort()) {
  const bytes = new Uint8Array(readFileSync(join(REAL, name)));
  const ms = builds.map(() => []);
  let verdicts = builds.map(() => null);
  for (let i = 0; i < runs; i++) {
    builds.forEach((b, k) => {
      const t0 = performance.now();
      const r = b.mod.diagnose_record(bytes, undefined, '', true, undefined, []);
      ms[k].push(performance.now() - t0);
      verdicts[k] = r.diagnosis.verdict?.probability;
    });
  }
  builds.forEach((b, k) => console.log(`${name}  ${b.dir}  median ${median(ms[k]).toFixed(0)} ms  [${ms[k].map((t) => t.toFixed(0)).join(' ')}]  P ${verdicts[k]}`));
}
