// Web Worker (module) for the heavy work: the comparison/fit, the diagnosis and the (b, c) sweep. It runs the
// same wasm as the page; the page draws the results (plotters-canvas needs an HtmlCanvasElement).
// Protocol: {type: 'init', module?} -> {type: 'ready'}; {type: 'compare'|'begin'|'job'|'advance'|'finish'|'followUp'|'sweep', id, …}
// -> {type: 'progress', id, done, total}*, then {type: 'result', id, …} or {type: 'error', id, message}.
// A diagnosis is begin, then rounds of jobs and advances, then finish (www/work.js shares the jobs
// between two such workers); its follow-up runs where it finished.
import init, { compare_record, diagnosis_begin, diagnosis_job, diagnosis_advance, diagnosis_finish, diagnosis_follow_up, sweep_row } from './pkg/pendulum_web.js';

let ready = null;

const jobs = {
  compare(m) {
    const t0 = performance.now();
    const comparison = compare_record(m.bytes, m.choice, m.query, m.tStart ?? undefined);
    return { comparison, ms: performance.now() - t0 };
  },
  begin: (m) => ({ jobs: diagnosis_begin(m.bytes, m.choice, m.query, m.lumped, m.tStart ?? undefined, m.ruleOut ?? []) }),
  job: (m) => ({ found: diagnosis_job(m.i) }),
  advance: (m) => ({ jobs: diagnosis_advance(m.found, m.lens, m.other) }),
  finish: () => diagnosis_finish(),
  followUp() {
    const t0 = performance.now();
    return { ...diagnosis_follow_up(), ms: performance.now() - t0 };
  },
  sweep(m, progress) {
    const t0 = performance.now();
    const power = new Float64Array(m.b.length * m.c.length);
    for (let i = 0; i < m.c.length; i++) {
      power.set(sweep_row(m.query, m.b, m.c[i], m.settle, m.dtOut), i * m.b.length);
      progress(i + 1, m.c.length);
    }
    return { power, ms: performance.now() - t0 };
  },
};

self.onmessage = async (e) => {
  const m = e.data;
  if (m.type === 'init') {
    ready = init(m.module ? { module_or_path: m.module } : undefined);
    try {
      await ready;
      self.postMessage({ type: 'ready' });
    } catch (err) {
      self.postMessage({ type: 'init-error', message: String(err?.message ?? err) });
    }
    return;
  }
  await ready;
  const progress = (done, total) => self.postMessage({ type: 'progress', id: m.id, done, total });
  try {
    const out = jobs[m.type](m, progress);
    self.postMessage({ type: 'result', id: m.id, ...out });
  } catch (err) {
    self.postMessage({ type: 'error', id: m.id, message: String(err?.message ?? err), kind: err?.kind });
  }
};
