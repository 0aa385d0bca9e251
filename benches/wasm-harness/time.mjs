// Times the wasm workloads in node: `node benches/wasm-harness/time.mjs <pkg-dir> [seconds-per-workload]`.
// <pkg-dir> holds the `wasm-bindgen --target nodejs` output of this crate (scripts/bench-report.sh
// builds it). Each workload is warmed up, then run until both 10 samples and the time budget are
// reached (at most 200 samples); prints JSON with the median, quartiles and answers.
import { createRequire } from 'node:module';
import { resolve } from 'node:path';

const [pkgDir, budget = '4'] = process.argv.slice(2);
if (!pkgDir) {
  console.error('usage: node time.mjs <pkg-dir> [seconds-per-workload]');
  process.exit(2);
}
const require = createRequire(import.meta.url);
const h = require(resolve(pkgDir, 'pendulum_wasm_harness.js'));

const quantile = (xs, p) => {
  const s = [...xs].sort((a, b) => a - b);
  const i = (s.length - 1) * p;
  const lo = Math.floor(i), hi = Math.ceil(i);
  return s[lo] + (s[hi] - s[lo]) * (i - lo);
};

function time(name, f, { warmup = 3, min = 10, max = 200 } = {}) {
  let answer;
  for (let i = 0; i < warmup; i++) answer = f();
  const samples = [];
  const t0 = performance.now();
  while (samples.length < min || (performance.now() - t0 < Number(budget) * 1000 && samples.length < max)) {
    const a = performance.now();
    answer = f();
    samples.push(performance.now() - a);
  }
  return { name, n: samples.length, median_ms: quantile(samples, 0.5), q1_ms: quantile(samples, 0.25), q3_ms: quantile(samples, 0.75), answer };
}

const rec = new h.Record();
const out = {
  node: process.version,
  first_period_s: h.still_air_first_period(),
  record_samples: rec.len(),
  results: [
    time('simulate_still_air_10s', () => h.simulate_still_air()),
    time('simulate_flow_generator_60s', () => h.simulate_flow_generator()),
    time('compare_10cycles_60hz', () => rec.compare()),
    time('diagnose_10cycles_60hz', () => rec.diagnose(), { warmup: 1, min: 10 }),
  ],
};
console.log(JSON.stringify(out, null, 2));
