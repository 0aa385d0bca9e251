// Runs heavy jobs (compare, diagnose, sweep) in the module Web Worker (www/worker.js), or, when no worker
// can start (e.g. a browser that refuses module workers from blob: URLs in the single-file build),
// in the main thread with a note. Same job code either way: the wasm functions compare_record,
// diagnosis_begin … diagnosis_finish, diagnosis_follow_up and sweep_row. A diagnosis shares its
// jobs with a second worker, the helper, where the machine has a second core.
import { compare_record, diagnosis_begin, diagnosis_job, diagnosis_advance, diagnosis_finish, diagnosis_follow_up, sweep_row } from './pkg/pendulum_web.js';

export class Work {
  /** worker: { url, type: 'module' | 'classic' }; wasmModule: a compiled WebAssembly.Module to
   * hand over, or null (the worker then loads the wasm next to its glue). */
  constructor(worker, wasmModule) {
    this.workerSpec = worker;
    this.wasmModule = wasmModule;
    this.worker = null;
    this.mode = 'starting';
    this.nextId = 1;
    this.waiting = new Map();
    this.helper = null;
    this.diagnosing = Promise.resolve();
  }

  /** Starts the helper, a second worker that shares a diagnosis' jobs (pendulum::diagnose::Diagnoser),
   * where this one is a worker and the machine has a second core; without it, diagnoses run here. */
  async startHelper() {
    if (this.mode !== 'worker' || (navigator.hardwareConcurrency ?? 1) < 2) return;
    const helper = new Work(this.workerSpec, this.wasmModule);
    if (await helper.start() === 'worker') this.helper = helper;
  }

  /** Diagnoses `payload`'s record (the arguments of diagnosis_begin): the baseline in every worker,
   * then round by round each job in whichever worker is free, and every worker told what all
   * found; the same diagnosis, to the bit, as in one worker. Resolves to diagnosis_finish's
   * { diagnosis, import, view, charts } with `ms` (wall time) and `workers`. A diagnosis asked for
   * while one runs waits for that one to stop at its next round. */
  async diagnose(payload) {
    const token = {};
    this.token = token;
    const before = this.diagnosing;
    const run = before.catch(() => {}).then(() => this.diagnoseNow(payload, token));
    this.diagnosing = run;
    return run;
  }

  async diagnoseNow(payload, token) {
    const t0 = performance.now();
    let pool = this.helper ? [this, this.helper] : [this];
    const begun = await Promise.allSettled(pool.map((w) => w.run('begin', payload)));
    if (begun[0].status === 'rejected') throw begun[0].reason;
    if (begun[1]?.status === 'rejected') pool = [this];
    let jobs = begun[0].value.jobs;
    while (jobs > 0) {
      if (token !== this.token) throw new Error('a newer diagnosis was asked for');
      const found = new Array(jobs), by = new Array(jobs);
      let next = 0;
      await Promise.all(pool.map(async (w, k) => {
        while (next < jobs) {
          const i = next++;
          found[i] = (await w.run('job', { i })).found;
          by[i] = k;
        }
      }));
      // Each result ends with the simulations its job ran; each worker adds the others'.
      const lens = Uint32Array.from(found, (f) => f.length - 1);
      const all = new Float64Array(lens.reduce((a, b) => a + b, 0));
      const sims = pool.map(() => 0);
      let at = 0;
      found.forEach((f, i) => {
        all.set(f.subarray(0, f.length - 1), at);
        at += f.length - 1;
        sims[by[i]] += f[f.length - 1];
      });
      const total = sims.reduce((a, b) => a + b, 0);
      const advanced = await Promise.all(pool.map((w, k) => w.run('advance', { found: all, lens, other: total - sims[k] })));
      jobs = advanced[0].jobs;
    }
    const r = await this.run('finish', {});
    return { ...r, ms: performance.now() - t0, workers: pool.length };
  }

  /** Starts the worker; resolves to 'worker' or 'main thread' (with the reason in this.note). */
  async start(timeoutMs = 8000) {
    try {
      const w = new Worker(this.workerSpec.url, { type: this.workerSpec.type });
      await new Promise((resolve, reject) => {
        const timer = setTimeout(() => reject(new Error(`no answer within ${timeoutMs} ms`)), timeoutMs);
        w.onmessage = (e) => {
          if (e.data.type === 'ready') { clearTimeout(timer); resolve(); }
          if (e.data.type === 'init-error') { clearTimeout(timer); reject(new Error(e.data.message)); }
        };
        w.onerror = (e) => { clearTimeout(timer); e.preventDefault?.(); reject(new Error(e.message || 'the worker failed to load')); };
        w.postMessage({ type: 'init', module: this.wasmModule ?? undefined });
      });
      w.onmessage = (e) => this.receive(e.data);
      w.onerror = null;
      this.worker = w;
      this.mode = 'worker';
    } catch (e) {
      this.mode = 'main thread';
      this.note = `Heavy work runs in the main thread (no Web Worker: ${e.message}); the animation pauses while it runs.`;
    }
    return this.mode;
  }

  receive(m) {
    const job = this.waiting.get(m.id);
    if (!job) return;
    if (m.type === 'progress') return job.onProgress?.(m.done, m.total);
    this.waiting.delete(m.id);
    if (m.type === 'result') job.resolve(m);
    else job.reject(Object.assign(new Error(m.message), { kind: m.kind }));
  }

  /** Runs job `type` ('compare' | 'begin' | 'job' | 'advance' | 'finish' | 'followUp' | 'sweep') with `payload`;
   * resolves to the result message. */
  run(type, payload, onProgress) {
    if (this.worker) {
      const id = this.nextId++;
      return new Promise((resolve, reject) => {
        this.waiting.set(id, { resolve, reject, onProgress });
        this.worker.postMessage({ type, id, ...payload });
      });
    }
    return mainThread[type](payload, onProgress);
  }
}

// The same jobs on the main thread, yielding between sweep rows so the page can repaint.
const frame = () => new Promise((r) => setTimeout(r, 0));
const mainThread = {
  async compare(m) {
    await frame();
    const t0 = performance.now();
    const comparison = compare_record(m.bytes, m.choice, m.query, m.tStart ?? undefined);
    return { comparison, ms: performance.now() - t0 };
  },
  async begin(m) {
    await frame();
    return { jobs: diagnosis_begin(m.bytes, m.choice, m.query, m.lumped, m.tStart ?? undefined, m.ruleOut ?? []) };
  },
  async job(m) {
    await frame();
    return { found: diagnosis_job(m.i) };
  },
  async advance(m) {
    return { jobs: diagnosis_advance(m.found, m.lens, m.other) };
  },
  async finish() {
    return diagnosis_finish();
  },
  async followUp() {
    await frame();
    const t0 = performance.now();
    return { ...diagnosis_follow_up(), ms: performance.now() - t0 };
  },
  async sweep(m, onProgress) {
    const t0 = performance.now();
    const power = new Float64Array(m.b.length * m.c.length);
    for (let i = 0; i < m.c.length; i++) {
      await frame();
      power.set(sweep_row(m.query, m.b, m.c[i], m.settle, m.dtOut), i * m.b.length);
      onProgress?.(i + 1, m.c.length);
    }
    return { power, ms: performance.now() - t0 };
  },
};
