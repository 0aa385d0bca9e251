// The page's diagnosis (diagnosis_begin … diagnosis_finish in one instance, as www/work.js runs it with one worker: import, lumped diagnosis with
// forecasts, the view) of every record in data/realdata/, run in Node on the page's own wasm —
// no browser, so one wasm instance serves every run and two builds can be interleaved:
//   node tests/e2e/perf-node.mjs [runs=5] [--only RECORD.csv] [--compare] [pkg-dir ...]   (default pkg-dir: www/pkg)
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
// --compare: time the compare panel's `compare_record` (the form's defaults: the paper's plate)
// instead of the diagnosis.
const cmpAt = args.indexOf('--compare');
const comparing = cmpAt >= 0 && args.splice(cmpAt, 1).length > 0;
const dirs = (args.length ? args : [join(ROOT, 'www', 'pkg')]).map((d) => resolve(d));
const builds = [];
for (const dir of dirs) {
  const mod = await import(join(dir, 'pendulum_web.js'));
  mod.initSync({ module: readFileSync(join(dir, 'pendulum_web_bg.wasm')) });
  builds.push({ dir, mod });
}
const REAL = join(ROOT, 'data', 'realdata');
// One lumped diagnosis in one wasm instance, as www/work.js runs it with one worker (a build from
// before the rounds, 85dd78c and earlier, exports diagnose_record instead).
const diagnose = (mod, bytes) => {
  if (mod.diagnose_record) return mod.diagnose_record(bytes, undefined, '', true, undefined, []);
  let jobs = mod.diagnosis_begin(bytes, undefined, '', true, undefined, []);
  while (jobs > 0) {
    const found = Array.from({ length: jobs }, (_, i) => mod.diagnosis_job(i));
    const lens = Uint32Array.from(found, (f) => f.length - 1);
    const all = new Float64Array(lens.reduce((a, b) => a + b, 0));
    let at = 0;
    for (const f of found) { all.set(f.subarray(0, f.length - 1), at); at += f.length - 1; }
    jobs = mod.diagnosis_advance(all, lens, 0);
  }
  return mod.diagnosis_finish();
};
const median = (xs) => [...xs].sort((a, b) => a - b)[xs.length >> 1];
console.log(`load average ${loadavg()[0].toFixed(1)}; ${runs} runs per record and build, interleaved`);
for (const name of readdirSync(REAL).filter((f) => f.endsWith('.csv') && (!only || f === only)).sort()) {
  const bytes = new Uint8Array(readFileSync(join(REAL, name)));
  const ms = builds.map(() => []);
  let verdicts = builds.map(() => null);
  for (let i = 0; i < runs; i++) {
    builds.forEach((b, k) => {
      const t0 = performance.now();
      if (comparing) {
        const c = b.mod.compare_record(bytes, undefined, '', undefined);
        ms[k].push(performance.now() - t0);
        verdicts[k] = `C ${c.best_c.toFixed(3)}`;
      } else {
        const r = diagnose(b.mod, bytes);
        ms[k].push(performance.now() - t0);
        verdicts[k] = `P ${r.diagnosis.verdict?.probability}`;
      }
    });
  }
  builds.forEach((b, k) => console.log(`${name}  ${b.dir}  median ${median(ms[k]).toFixed(0)} ms  [${ms[k].map((t) => t.toFixed(0)).join(' ')}]  ${verdicts[k]}`));
}
