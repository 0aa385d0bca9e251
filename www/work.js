// Runs heavy jobs (compare, diagnose, sweep) in the module Web Worker (www/worker.js), or, when no worker
// can start (e.g. a browser that refuses module workers from blob: URLs in the single-file build),
// in the main thread with a note. Same job code either way: the wasm functions compare_record,
// diagnose_record, diagnosis_follow_up and sweep_row.
import { compare_record, diagnose_record, diagnosis_follow_up, sweep_row } from './pkg/pendulum_web.js';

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

  /** Runs job `type` ('compare' | 'diagnose' | 'followUp' | 'sweep') with `payload`; resolves to the result message. */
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
  async diagnose(m) {
    await frame();
    const t0 = performance.now();
    const { diagnosis, import: read, view, charts } = diagnose_record(m.bytes, m.choice, m.query, m.lumped, m.tStart ?? undefined);
    return { diagnosis, import: read, view, charts, ms: performance.now() - t0 };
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
