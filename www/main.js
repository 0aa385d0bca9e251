// The page: wires the form, the animation, the charts, the import/compare panel and the sweep to
// the wasm Session (bindings/src/lib.rs). All model work is in Rust; this file only moves values.
//
// Served (scripts/serve.sh): this module loads ./pkg/pendulum_web_bg.wasm next to the glue.
// Single file (dist/pendulum.html, scripts/make-single-html.mjs): the modules come as blob: URLs
// and the wasm as base64 from globalThis.PENDULUM_BUNDLE.
import init, { Session, version, diagnosis_effects, effect_table } from './pkg/pendulum_web.js';
import { PlateView } from './anim.js';
import { Plots, download } from './plots.js';
import { buildFields, formToQuery, queryToForm, inputFor, setEffects } from './state.js';
import { Work } from './work.js';

const t0 = performance.now();
const $ = (id) => document.getElementById(id);
const bundle = globalThis.PENDULUM_BUNDLE;
let wasmModule = null;
if (bundle) {
  wasmModule = await WebAssembly.compile(bundle.wasmBytes());
  await init({ module_or_path: wasmModule });
} else {
  await init();
}
const EFFECT_ROWS = effect_table();
setEffects(EFFECT_ROWS);

const session = new Session();
const form = $('settings');
const statusEl = $('status');

/** Status line: plain text only (messages may quote file contents). */
function status(text, kind = 'info') {
  statusEl.textContent = text;
  statusEl.dataset.kind = kind;
}
const errorText = (e) => String(e?.message ?? e);

// ---- settings: URL fragment -> session -> form ---------------------------------------------
buildFields(form);
let urlMessage = '';
{
  const r = session.load_url(location.hash.slice(1));
  queryToForm(form, r.query);
  if (r.errors.length) {
    urlMessage = `Link: ${r.errors.map((e) => `parameter '${e.key}' not used (${e.message})`).join('; ')}; the default was used instead.`;
  }
}

// ---- animation --------------------------------------------------------------------------------
const view = new PlateView($('anim'));
const plots = new Plots(session, document.querySelectorAll('figure.plot'), (m) => status(m, 'error'));
const timeInput = $('time');
const anim = { t: 0, tEnd: 1, playing: true, speed: 1, last: null, phiDeg: null, omega: null, dt: 0.01 };
// Frame statistics for tests/e2e/perf.mjs: interval between frames and work per frame, ms.
const frames = { interval: [], work: [] };
globalThis.__pendulumFrames = frames;

function showRun(summary) {
  const s = (k) => session.series(k);
  const t = s('t');
  view.setRun({ t, phi: s('phi'), v0: s('v0'), length_m: summary.length_m, spring: summary.spring_nm_per_rad, damper: summary.damper_nms_per_rad, vmax: summary.max_abs_v0_m_s });
  anim.phiDeg = s('phi_deg');
  anim.omega = s('omega');
  anim.tEnd = t[t.length - 1];
  anim.dt = t.length > 1 ? t[1] - t[0] : 0.01;
  anim.t = Math.min(anim.t, anim.tEnd);
  timeInput.max = String(anim.tEnd);
  timeInput.step = String(anim.dt);
}

function frame(now) {
  const w0 = performance.now();
  if (anim.last !== null) frames.interval.push(now - anim.last);
  const dtReal = anim.last === null ? 0 : Math.min(0.1, (now - anim.last) / 1000);
  anim.last = now;
  if (anim.playing && anim.phiDeg) {
    anim.t += dtReal * anim.speed;
    if (anim.t > anim.tEnd) anim.t = 0;
  }
  paint(!anim.playing);
  frames.work.push(performance.now() - w0);
  if (frames.work.length > 4000) { frames.work.splice(0, 2000); frames.interval.splice(0, 2000); }
  requestAnimationFrame(frame);
}

const timeOut = $('time-out');
let paints = 0;
/** Draws the plate and the plot cursors at anim.t; the slider and read-out at 10 Hz while
 * playing (each update of a form control costs a layout), at once otherwise. */
function paint(controls = true) {
  view.resize();
  plots.checkDpr();
  view.draw(anim.t);
  if (anim.phiDeg) plots.cursor(anim.t, view.at(anim.phiDeg, anim.t), view.at(anim.omega, anim.t));
  if (controls || ++paints % 6 === 0) {
    timeInput.value = String(anim.t);
    timeOut.value = `${anim.t.toFixed(2)} s`;
  }
}

function setPlaying(on) {
  anim.playing = on;
  $('play').textContent = on ? 'Pause' : 'Play';
  $('play').setAttribute('aria-pressed', String(on));
}
$('play').addEventListener('click', () => setPlaying(!anim.playing));
const step = (k) => { setPlaying(false); anim.t = Math.min(anim.tEnd, Math.max(0, anim.t + k / 30)); paint(); };
$('step').addEventListener('click', () => step(1));
$('step-back').addEventListener('click', () => step(-1));
$('speed').addEventListener('change', (e) => { anim.speed = Number(e.target.value); });
timeInput.addEventListener('input', () => { anim.t = Number(timeInput.value); paint(false); timeOut.value = `${anim.t.toFixed(2)} s`; });
$('anim').tabIndex = 0;
$('anim').addEventListener('keydown', (e) => {
  if (e.key === ' ') { e.preventDefault(); setPlaying(!anim.playing); }
  if (e.key === 'ArrowRight') { e.preventDefault(); step(1); }
  if (e.key === 'ArrowLeft') { e.preventDefault(); step(-1); }
});

// ---- simulate on change -----------------------------------------------------------------------
let lastQuery = '';
function markInvalid(key) {
  for (const el of form.querySelectorAll('[aria-invalid="true"]')) el.removeAttribute('aria-invalid');
  const el = key && inputFor(form, key);
  if (el) el.setAttribute('aria-invalid', 'true');
}

/** Validates the form in Rust and simulates; on an error the previous run stays on screen. */
function simulateNow({ force = false } = {}) {
  const q = formToQuery(form);
  if (q === lastQuery && !force) return;
  let canonical;
  try {
    canonical = session.configure(q);
  } catch (e) {
    markInvalid(e.key);
    status(`Not simulated: ${errorText(e)}. The previous run stays on screen.`, 'error');
    return;
  }
  markInvalid(null);
  lastQuery = q;
  const s0 = performance.now();
  let summary;
  try {
    summary = session.simulate();
  } catch (e) {
    markInvalid(e.key);
    status(`Simulation failed: ${errorText(e)}. The previous run stays on screen.`, 'error');
    return;
  }
  const simMs = performance.now() - s0;
  showRun(summary);
  const drawMs = plots.redraw(['phi', 'omega', 'power', 'phase']);
  history.replaceState(null, '', `#${canonical}`);
  $('sim-summary').textContent = describe(summary);
  status(`Simulated ${summary.samples.toLocaleString('en')} samples in ${simMs.toFixed(0)} ms; plots drawn in ${drawMs.toFixed(0)} ms.`);
  if (measured) scheduleCompare();
  markStale();
}

function describe(s) {
  const parts = [];
  if (s.first_period_s != null) {
    const ref = s.ref_c != null && s.ref_first_period_s != null ? ` (C = ${s.ref_c}: ${s.ref_first_period_s.toFixed(4)} s)` : '';
    parts.push(`first period ${s.first_period_s.toFixed(4)} s${ref}`);
  }
  if (s.last_amplitude_deg != null) parts.push(`last amplitude ${s.last_amplitude_deg.toFixed(2)}°`);
  if (s.damper_nms_per_rad > 0) parts.push(`harvested ${s.energy_j.toPrecision(3)} J, mean power ${(s.mean_power_w ?? 0).toPrecision(3)} W`);
  parts.push(`${s.steps} integrator steps; energy balance error ${s.energy_balance_error_j.toExponential(1)} J`);
  return parts.join(', ') + '.';
}

let debounce;
form.addEventListener('input', (e) => {
  if (e.target.tagName === 'SELECT') return;
  clearTimeout(debounce);
  debounce = setTimeout(simulateNow, 300);
});
form.addEventListener('change', (e) => {
  if (e.target.tagName !== 'SELECT') return;
  buildFields(form);
  simulateNow();
});
form.addEventListener('submit', (e) => e.preventDefault());

function applyQuery(q, what) {
  try {
    queryToForm(form, session.configure(q));
  } catch (e) {
    status(`${what}: ${errorText(e)}`, 'error');
    return;
  }
  anim.t = 0;
  simulateNow({ force: true });
}
$('preset').addEventListener('change', (e) => applyQuery(e.target.value, 'Preset'));
$('reset').addEventListener('click', () => { $('preset').value = ''; applyQuery('', 'Reset'); });
$('copy-link').addEventListener('click', async () => {
  try {
    await navigator.clipboard.writeText(location.href);
    status('Link with the model settings copied (the measurement is not part of it).');
  } catch {
    status(`Link: ${location.href}`);
  }
});
$('export-csv').addEventListener('click', () => {
  try {
    download(new Blob([session.csv()], { type: 'text/csv' }), 'pendulum-simulation.csv');
  } catch (e) {
    status(`Export: ${errorText(e)}`, 'error');
  }
});

// ---- heavy work -------------------------------------------------------------------------------
// Served: a module worker. Single file: a classic worker from a blob: URL (see make-single-html).
const workerSpec = bundle?.worker ?? { url: new URL('./worker.js', import.meta.url), type: 'module' };
const work = new Work(workerSpec, wasmModule);
const workReady = work.start().then((mode) => {
  document.documentElement.dataset.worker = mode;
  if (work.note) $('worker-note').textContent = work.note;
  // The diagnosis' second worker starts in the background; a diagnosis asked for before it is up uses one.
  work.startHelper().then(() => { document.documentElement.dataset.helper = work.helper ? 'worker' : 'none'; });
});

// ---- measurement import and comparison -------------------------------------------------------
let measured = null; // the file on screen: { bytes, name, choice }
let attempt = null; // the last file tried (the same unless that import failed)
let comparisonData = null;
let importSeq = 0;

async function readFile(file) {
  // A video goes to the video panel (www/video.js, loaded only now); its track comes back here
  // as a record, exactly as if its CSV had been dropped.
  const video = await import('./video.js');
  if (video.isVideo(file, new Uint8Array(await file.slice(0, 16).arrayBuffer()))) {
    return video.openVideo(file, { onRecord: (bytes, name) => importBytes(bytes, name, {}), status });
  }
  const bytes = new Uint8Array(await file.arrayBuffer());
  $('angle-unit').value = 'auto';
  $('time-unit').value = 'auto';
  importBytes(bytes, file.name, {});
}

/** Imports in Rust; on an error the message (with the line) is shown and the previous data stay.
 * `mystery`: the record is the open mystery measurement (any other import leaves that mode). */
function importBytes(bytes, name, choice, mystery = false) {
  attempt = { bytes, name, choice, mystery };
  document.documentElement.dataset.importSeq = String(++importSeq);
  let report;
  try {
    report = session.import_file(bytes, choice);
  } catch (e) {
    const kept = measured ? ` The previous data (${measured.name}) stay on screen.` : '';
    status(`Could not import ${name}: ${errorText(e)}.${kept}`, 'error');
    $('import-error').textContent = `Could not import ${name}: ${errorText(e)}.${kept}`;
    document.documentElement.dataset.importError = e.kind ?? 'unreadable';
    // Offer the input that fixes it: the column pickers (with the file's columns), the pivot of
    // an (x, y) track, a unit.
    if (e.columns) fillColumns({ columns: e.columns, column_units: [], candidates: e.candidates ?? [], time_index: choice.time_column, angle_index: choice.angle_column });
    $('pivot-choices').hidden = !['pivot_needed', 'no_angle_column'].includes(e.kind) && choice.pivot_x == null;
    if (e.kind === 'pivot_needed') $('pivot-x').focus();
    if (e.kind === 'counts_need_unit' || e.kind === 'time_unit_unclear') {
      $('import-choices').hidden = false;
      $(e.kind === 'counts_need_unit' ? 'angle-unit' : 'time-unit').focus();
    }
    return false;
  }
  delete document.documentElement.dataset.importError;
  $('import-error').textContent = '';
  measured = attempt;
  if (!mystery) leaveMystery();
  clearDiagnosis();
  $('pivot-choices').hidden = !report.pivot;
  const notes = report.notes.length ? ` Notes: ${report.notes.join(' ')}` : '';
  $('import-summary').textContent = `${name}: ${report.summary} (${report.dialect}).${notes}`;
  fillColumns(report);
  status(`Imported ${name}: ${report.rows.toLocaleString('en')} rows.`);
  document.documentElement.dataset.rows = String(report.rows);
  document.documentElement.dataset.tLast = String(report.t_last_s);
  session.clear_comparison();
  comparisonData = null;
  $('export-json').disabled = true;
  $('compare-table').tBodies[0].replaceChildren();
  $('compare-notes').textContent = '';
  plots.redraw(['compare', 'residual']);
  // Angular velocity only (a gyroscope): no angle to compare, but the diagnosis fits the rate.
  // A phone swinging as the bob is no plate of known geometry, so the lumped model is ticked.
  measured.omegaOnly = Boolean(report.omega_only);
  setText('import-limit', report.omega_only ? `Imported, not compared: ${report.omega_only}.` : '');
  updateDiagnoseButton();
  if (measured.omegaOnly) $('diagnose-lumped').checked = true;
  ruleOutBoxes();
  if (measured.omegaOnly) {
    status(`Imported ${name}: ${report.rows.toLocaleString('en')} rows of angular velocity only: press Diagnose (it fits the model's φ̇ to the rate; “lumped” ticked, as a phone is no plate).`);
    document.documentElement.dataset.compare = 'unsupported';
    return true;
  }
  document.documentElement.dataset.compare = 'running';
  runCompare();
  return true;
}

function fillColumns(report) {
  const box = $('import-choices');
  box.hidden = false;
  for (const [id, index] of [['time-col', report.time_index], ['angle-col', report.angle_index]]) {
    const sel = $(id);
    const opts = report.columns.map((name, i) => {
      const unit = report.column_units[i] ? ` (${report.column_units[i]})` : '';
      const o = new Option(`${i}: ${name}${unit}`, String(i));
      if (id === 'angle-col' && report.candidates.length > 1 && report.candidates.includes(i)) o.textContent += ' — candidate';
      return o;
    });
    sel.replaceChildren(...opts);
    if (index != null) sel.value = String(index);
    else sel.selectedIndex = -1;
  }
  box.classList.toggle('ambiguous', report.candidates.length > 1);
}

/** Re-imports the last file tried with one more choice (column, unit, pivot). */
function reimport(extra) {
  if (attempt) importBytes(attempt.bytes, attempt.name, { ...attempt.choice, ...extra }, attempt.mystery);
}
$('time-col').addEventListener('change', (e) => reimport({ time_column: Number(e.target.value) }));
$('angle-col').addEventListener('change', (e) => reimport({ angle_column: Number(e.target.value) }));
$('angle-unit').addEventListener('change', (e) => reimport({ angle_unit: e.target.value }));
$('time-unit').addEventListener('change', (e) => reimport({ time_unit: e.target.value }));
$('pivot-apply').addEventListener('click', () => {
  const x = $('pivot-x').valueAsNumber, y = $('pivot-y').valueAsNumber;
  if (!Number.isFinite(x) || !Number.isFinite(y)) return status('Pivot: give both x and y (numbers, in the track’s units).', 'error');
  reimport({ pivot_x: x, pivot_y: y });
});

$('file').addEventListener('change', (e) => { if (e.target.files[0]) readFile(e.target.files[0]); e.target.value = ''; });
document.addEventListener('dragover', (e) => { e.preventDefault(); $('drop').classList.add('over'); });
document.addEventListener('dragleave', (e) => { if (!e.relatedTarget) $('drop').classList.remove('over'); });
document.addEventListener('drop', (e) => {
  e.preventDefault();
  $('drop').classList.remove('over');
  const f = e.dataTransfer?.files?.[0];
  if (f) readFile(f);
});

$('auto-align').addEventListener('change', (e) => { $('t-start').disabled = e.target.checked; runCompare(); });
$('t-start').addEventListener('input', () => scheduleCompare());

let compareTimer;
function scheduleCompare() {
  clearTimeout(compareTimer);
  compareTimer = setTimeout(runCompare, 250);
}

let compareSeq = 0;
async function runCompare() {
  if (!measured || measured.omegaOnly) return;
  await workReady;
  const seq = ++compareSeq;
  const tStart = $('auto-align').checked ? null : $('t-start').valueAsNumber;
  if (tStart !== null && !Number.isFinite(tStart)) return status('Time shift: enter the data time at which the model starts, in s.', 'error');
  $('compare-progress').hidden = false;
  document.documentElement.dataset.compare = 'running';
  try {
    const r = await work.run('compare', { bytes: measured.bytes, choice: measured.choice, query: session.query(), tStart });
    if (seq !== compareSeq) return;
    const comparison = r.comparison;
    session.set_comparison(comparison);
    comparisonData = comparison;
    showComparison(comparison, r.ms);
    globalThis.__pendulumCompareMs = r.ms;
    document.documentElement.dataset.compare = 'done';
  } catch (e) {
    if (seq !== compareSeq) return;
    status(`Comparison: ${errorText(e)}. The measured data are shown without model curves.`, 'error');
    $('compare-notes').textContent = `Comparison: ${errorText(e)}.`;
    document.documentElement.dataset.compare = 'error';
  } finally {
    if (seq === compareSeq) $('compare-progress').hidden = true;
  }
}

/** A note from the core (lower case, no full stop) as a sentence of a paragraph. */
const sentence = (n) => `${n[0].toUpperCase()}${n.slice(1)}${/[.!?]$/.test(n) ? '' : '.'}`;

function showComparison(c, ms) {
  plots.redraw(['compare', 'residual']);
  const rows = c.curves.map((k) => {
    const tr = document.createElement('tr');
    const meanAmp = k.amplitude_error_deg.length ? k.amplitude_error_deg.reduce((a, v) => a + Math.abs(v), 0) / k.amplitude_error_deg.length : NaN;
    // '–' where a figure could not be measured (a model curve with no period: NaN from the core).
    const fixed = (v, d) => (Number.isFinite(v) ? v.toFixed(d) : '–');
    for (const v of [k.label, fixed(k.rms_deg, 3), fixed(k.period_error_pct, 2), fixed(meanAmp, 3)]) {
      const td = document.createElement(tr.childElementCount ? 'td' : 'th');
      td.textContent = v;
      tr.append(td);
    }
    return tr;
  });
  $('compare-table').tBodies[0].replaceChildren(...rows);
  if ($('auto-align').checked) $('t-start').value = c.t_start_s.toFixed(3);
  $('compare-notes').textContent = [`Model from data time ${c.t_start_s.toFixed(3)} s (φ₀ = ${(c.phi0_rad * 180 / Math.PI).toFixed(2)}°, φ̇₀ = ${c.omega0_rad_s.toFixed(3)} rad/s); best-fit C = ${c.best_c.toFixed(3)}${Number.isFinite(c.best_c_sigma) ? ` ± ${c.best_c_sigma.toFixed(3)}` : ' (its uncertainty cannot be computed here)'}; data period ${c.data_period_s.toFixed(4)} s.`, ...c.notes.map(sentence)].join(' ');
  $('export-json').disabled = false;
  status(`Compared in ${ms.toFixed(0)} ms (${work.mode}).`);
}

$('export-json').addEventListener('click', () => {
  if (!comparisonData) return;
  const text = JSON.stringify({ settings: session.query(), measurement: measured?.name ?? '', comparison: comparisonData });
  download(new Blob([text], { type: 'application/json' }), 'pendulum-comparison.json');
});

// ---- diagnosis (pendulum::diagnose in the worker) and the mystery measurement -----------------
// The worker returns the core's diagnosis as a JSON-shaped object (exported), a view with every number
// already formatted (bindings/src/diagnosis.rs) and the chart series (handed to the Session).
// Everything shown is set with textContent.
let diagnosisData = null;
/** Which hypotheses of the diagnosis shown are in the verdict's class (see showSure). */
let diagnosisClass = [];
let diagnosisQuery = null;
let diagSeq = 0;
const mystery = { open: false, revealed: false };
const DIAG_CHARTS = ['diag-fit', 'diag-residual', 'diag-gap'];
const DIAG_TEXTS = ['diagnose-error', 'diagnose-confidence', 'diagnose-keep', 'diagnose-sensor', 'diagnose-separate', 'diagnose-stale', 'diagnose-baseline', 'diagnose-check',
  'diagnose-release', 'diagnose-gap', 'diagnose-damping', 'diagnose-rest', 'diagnose-pairs', 'diagnose-elapsed', 'loss-summary'];
const EFFECTS = diagnosis_effects(false, false);
$('mystery-guess').append(...EFFECTS.map((e) => new Option(e, e)));

/** One box per candidate of the mode and the record's kind (the wasm's list, the form's labels);
 * ticks kept by name. */
function ruleOutBoxes() {
  const box = $('diagnose-rule-out');
  const ticked = new Set(ruledOut());
  const label = Object.fromEntries(EFFECT_ROWS.map((r) => [r.name, r.label]));
  const boxes = diagnosis_effects($('diagnose-lumped').checked, Boolean(measured?.omegaOnly)).map((name) => {
    const input = Object.assign(document.createElement('input'), { type: 'checkbox', checked: ticked.has(name) });
    input.dataset.ruleOut = name;
    const l = document.createElement('label');
    l.append(input, ` ${label[name] ?? name}`);
    return l;
  });
  box.replaceChildren(box.querySelector('legend'), ...boxes);
}
/** The names ticked as ruled out. */
function ruledOut() {
  return [...$('diagnose-rule-out').querySelectorAll('input[data-rule-out]:checked')].map((b) => b.dataset.ruleOut);
}
ruleOutBoxes();

function setText(id, text) { $(id).textContent = text ?? ''; }

function updateDiagnoseButton() {
  $('diagnose-run').disabled = !measured || (mystery.open && !mystery.revealed);
}

function clearDiagnosis() {
  diagSeq++;
  session.clear_diagnosis();
  diagnosisData = null;
  diagnosisQuery = null;
  for (const id of DIAG_TEXTS) setText(id, '');
  $('diagnose-verdict').hidden = true;
  $('diagnose-table').tBodies[0].replaceChildren();
  $('loss-table').tBodies[0].replaceChildren();
  $('diagnose-loss').hidden = true;
  $('diagnose-notes').replaceChildren();
  $('export-diagnosis').disabled = true;
  $('diagnose-progress').hidden = true;
  $('diagnose-results').hidden = true;
  delete document.documentElement.dataset.diagnose;
  delete document.documentElement.dataset.limits;
  plots.redraw(DIAG_CHARTS);
  updateDiagnoseButton();
}

function markStale() {
  setText('diagnose-stale', diagnosisQuery && diagnosisQuery !== session.query()
    ? 'The model settings changed since this diagnosis; press “Diagnose” to update it.' : '');
}

/** Runs the diagnosis of the measurement on screen in the worker; resolves to the view or null. */
async function runDiagnosis() {
  if (!measured) return null;
  const seq = ++diagSeq;
  document.documentElement.dataset.diagnose = 'running';
  await workReady;
  if (seq !== diagSeq) return null;
  const tStart = $('auto-align').checked ? null : $('t-start').valueAsNumber;
  if (tStart !== null && !Number.isFinite(tStart)) {
    status('Time shift: enter the data time at which the model starts, in s.', 'error');
    document.documentElement.dataset.diagnose = 'error';
    return null;
  }
  const query = session.query();
  const bar = $('diagnose-progress');
  bar.hidden = false;
  $('diagnose-run').disabled = true;
  setText('diagnose-error', '');
  const t0 = performance.now();
  const tick = setInterval(() => setText('diagnose-elapsed', `diagnosing… ${((performance.now() - t0) / 1000).toFixed(1)} s`), 100);
  try {
    const r = await work.diagnose({ bytes: measured.bytes, choice: measured.choice, query, lumped: $('diagnose-lumped').checked, tStart, ruleOut: ruledOut() });
    if (seq !== diagSeq) return null;
    session.set_diagnosis(r.charts);
    diagnosisData = { ...r.diagnosis, import: r.import };
    diagnosisQuery = query;
    document.documentElement.dataset.limits = 'running';
    showDiagnosis(r.view, r.ms);
    setText('diagnose-elapsed', `diagnosed in ${(r.ms / 1000).toFixed(2)} s (${workers(r)})`);
    globalThis.__pendulumDiagnoseMs = r.ms;
    document.documentElement.dataset.diagnose = 'done';
    fillLimits(seq, r);
    return r.view;
  } catch (e) {
    if (seq !== diagSeq) return null;
    setText('diagnose-elapsed', '');
    status(`Diagnosis: ${errorText(e)}`, 'error');
    setText('diagnose-error', `Diagnosis: ${errorText(e)}.`);
    document.documentElement.dataset.diagnose = 'error';
    return null;
  } finally {
    clearInterval(tick);
    if (seq === diagSeq) {
      bar.hidden = true;
      updateDiagnoseButton();
    }
  }
}

/** Where a diagnosis `r` ran: "main thread", "worker" or "2 workers". */
const workers = (r) => (work.mode === 'worker' && r.workers > 1 ? `${r.workers} workers` : work.mode);

/** The detection limits and a tie's advice for the diagnosis just shown (run `seq`), computed in
 * the worker after the verdict is on screen: merged into the exported JSON, the limits table and
 * the advice list. */
async function fillLimits(seq, diagnosed) {
  const root = document.documentElement.dataset;
  try {
    const r = await work.run('followUp', {});
    if (seq !== diagSeq) return;
    const d = diagnosisData;
    d.limits = r.limits;
    d.verdict.advice = r.advice;
    d.simulations += r.simulations;
    root.limits = 'done';
    showSure(d, diagnosisClass, r.limits_report);
    showAdvice(r.advice_report);
    setText('diagnose-elapsed', `diagnosed in ${(diagnosed.ms / 1000).toFixed(2)} s (${workers(diagnosed)}), detection limits${d.verdict.advice.length ? ' and advice' : ''} in ${(r.ms / 1000).toFixed(2)} s`);
  } catch (e) {
    if (seq !== diagSeq) return;
    $('limits-table').caption.textContent = `What this record rules out: the detection limits failed (${errorText(e)})`;
    root.limits = 'error';
  }
}

/** A table row of plain-text cells (the first a row header). */
function textRow(cells) {
  const tr = document.createElement('tr');
  for (const [i, v] of cells.entries()) {
    const c = document.createElement(i ? 'td' : 'th');
    if (!i) c.scope = 'row';
    c.textContent = v;
    tr.append(c);
  }
  return tr;
}

/** A row of the effects table: the report's formatted row `e` with its overlay colour. */
function effectRow(e, color, on) {
  const tr = document.createElement('tr');
  tr.dataset.effect = e.effect;
  tr.dataset.status = e.status;
  tr.classList.add(e.status.replace(' ', '-'));
  const cell = (text, cls) => {
    const td = document.createElement('td');
    if (cls) td.className = cls;
    td.textContent = text;
    tr.append(td);
    return td;
  };
  const toggle = cell('', 'toggle');
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.checked = on.has(e.effect);
  box.dataset.effect = e.effect;
  box.setAttribute('aria-label', `overlay the fit with ${e.effect}`);
  const swatch = document.createElement('span');
  swatch.className = 'swatch';
  swatch.style.backgroundColor = color; // CSSOM, not a style attribute: allowed by the CSP
  toggle.append(box, swatch);
  const name = document.createElement('th');
  name.scope = 'row';
  name.textContent = e.name;
  tr.append(name);
  cell(e.param, 'param');
  cell(e.rms);
  cell(e.delta_bic);
  cell(e.forecast);
  const why = cell(e.status, 'why');
  const small = document.createElement('small');
  small.textContent = e.why;
  why.append(small);
  cell(e.probability);
  return tr;
}

/** Each hypothesis' own probability as ranked bars, from the core's diagnosis JSON
 * (`effects[].probability`, `pairs[].probability`, `none_own_probability`; `none_probability` is
 * none's class', which may hold twins), the verdict's class marked (`inClass`: the report's
 * `none_in_class`, then its rows' `in_class`, the effects and the pairs), and the detection
 * limits as the report words them (`limits`: the report's `limits`, null while they are
 * computed). */
function showSure(d, inClass, limits) {
  $('diagnose-sure').hidden = !d;
  if (!d) return;
  const others = [...d.effects, ...d.pairs].map((e) => ({ name: e.effect, p: e.probability }));
  const hyps = [{ name: 'none', p: d.none_own_probability }, ...others]
    .map((h, i) => ({ ...h, inClass: inClass[i] }))
    .filter((h) => Number.isFinite(h.p)).sort((a, b) => b.p - a.p);
  // The ranked head: every hypothesis above 0.1 %, at least the best three.
  const shown = hyps.filter((h, i) => i < 3 || h.p >= 1e-3);
  $('prob-bars').replaceChildren(...shown.map((h) => {
    const li = document.createElement('li');
    li.dataset.hypothesis = h.name;
    li.classList.toggle('in-class', h.inClass);
    const label = document.createElement('span');
    label.className = 'label';
    label.textContent = h.name;
    label.title = h.inClass ? `${h.name}: in the verdict's class` : h.name;
    const bar = document.createElement('span');
    bar.className = 'bar';
    bar.style.width = `${Math.max(0.5, h.p * 100).toFixed(1)}%`; // CSSOM: allowed by the CSP
    const value = document.createElement('span');
    value.className = 'value';
    value.textContent = h.p >= 1e-3 ? `${(h.p * 100).toFixed(1)} %` : '< 0.1 %';
    li.append(label, bar, value);
    return li;
  }));
  $('limits-table').caption.textContent = limits ? limits.caption : 'What this record rules out: computing the detection limits…';
  $('limits-table').tBodies[0].replaceChildren(...(limits?.rows ?? []).map((l) => {
    const tr = textRow([l.effect, l.magnitude, l.words]);
    tr.dataset.effect = l.effect;
    return tr;
  }));
}

/** A tie's advice as the report words it (`advice`: the report's `advice`, null without a tie):
 * the candidate experiments, best first, with the ΔBIC each is expected to put between the
 * verdict's effect and its tied rivals. */
function showAdvice(advice) {
  $('diagnose-advice').hidden = !advice;
  if (!advice) return;
  const kinds = diagnosisData.verdict.advice.map((a) => a.change.kind);
  $('advice-caption').textContent = advice.caption;
  $('advice-list').replaceChildren(...advice.lines.map((line, i) => {
    const li = document.createElement('li');
    li.dataset.experiment = kinds[i];
    li.textContent = line;
    return li;
  }));
}

/** Places the core's report (src/diagnose/report.rs words and formats every sentence; the view
 * adds the overlay colours and the loss table). */
function showDiagnosis(v, ms) {
  const r = v.report;
  $('diagnose-results').hidden = false;
  $('diagnose-verdict').hidden = false;
  setText('diagnose-verdict', r.verdict);
  setText('diagnose-confidence', r.confidence);
  const verdict = diagnosisData.verdict; // the core's verdict, as the diagnosis JSON has it
  $('diagnose-confidence').dataset.level = verdict.confidence;
  setText('diagnose-keep', r.keep_in_mind ?? '');
  setText('diagnose-sensor', r.sensor ?? '');
  setText('diagnose-separate', r.separate ?? '');
  setText('diagnose-evidence', r.evidence);
  setText('diagnose-baseline', r.baseline);
  setText('diagnose-check', r.baseline_check);
  setText('diagnose-release', r.release);
  setText('diagnose-gap', r.gap);
  setText('diagnose-damping', r.damping);
  setText('diagnose-rest', r.rest ?? '');
  setText('diagnose-stale', '');
  $('diagnose-loss').hidden = !v.loss;
  $('loss-table').caption.textContent = v.loss?.caption ?? '';
  $('loss-table').tBodies[0].replaceChildren(...(v.loss?.rows ?? []).map((row) => {
    const tr = textRow([row.term, row.model, row.regression, row.share, row.si, row.agrees]);
    tr.dataset.term = row.key;
    tr.classList.toggle('dominant', row.dominant);
    return tr;
  }));
  setText('loss-summary', r.loss ?? '');
  const on = new Set(session.overlay());
  // RMS and forecast columns: ° for an angle record, °/s for an angular-velocity record.
  const head = $('diagnose-table').tHead.rows[0].cells;
  head[3].textContent = `RMS [${r.unit}]`;
  head[5].textContent = `Forecast RMS [${r.unit}]`;
  $('diagnose-table').tBodies[0].replaceChildren(...r.rows.slice(0, v.singles).map((e, i) => effectRow(e, v.colors[i], on)));
  setText('diagnose-pairs', r.pairs);
  diagnosisClass = [r.none_in_class, ...r.rows.map((row) => row.in_class)];
  showSure(diagnosisData, diagnosisClass, null);
  $('diagnose-advice').hidden = true;
  $('diagnose-notes').replaceChildren(...r.notes.map((n) => { const li = document.createElement('li'); li.textContent = n; return li; }));
  $('export-diagnosis').disabled = false;
  plots.redraw(DIAG_CHARTS);
  status(`Diagnosed in ${ms.toFixed(0)} ms (${work.mode}): ${verdict.effect}.`);
}

$('diagnose-table').addEventListener('change', (e) => {
  if (!e.target.matches('input[type=checkbox][data-effect]')) return;
  const names = [...$('diagnose-table').querySelectorAll('input[type=checkbox][data-effect]:checked')].map((b) => b.dataset.effect);
  session.set_overlay(names);
  plots.redraw(['diag-fit', 'diag-residual']);
});
$('diagnose-run').addEventListener('click', () => runDiagnosis());
$('diagnose-lumped').addEventListener('change', () => { ruleOutBoxes(); if (diagnosisData) markStale(); });
$('export-diagnosis').addEventListener('click', () => {
  if (!diagnosisData) return;
  const text = JSON.stringify({ settings: diagnosisQuery ?? session.query(), measurement: measured?.name ?? '', lumped: $('diagnose-lumped').checked, diagnosis: diagnosisData });
  download(new Blob([text], { type: 'application/json' }), 'pendulum-diagnosis.json');
});

function leaveMystery() {
  if (!mystery.open) return;
  session.mystery_forget();
  mystery.open = false;
  $('mystery').hidden = true;
  delete document.documentElement.dataset.mystery;
}

/** Generates a hidden-effect record (random series and case), loads its plate into the form and
 * the record as the measurement. */
$('mystery-new').addEventListener('click', () => {
  const [seed, pick] = crypto.getRandomValues(new Uint32Array(2));
  const r = session.mystery_new(seed, pick % 9000);
  const set = (k, v) => { form.elements[k].value = String(+v.toPrecision(5)); };
  set('L', r.length_m); set('B', r.width_m); set('m', r.mass_kg); set('rho', r.density_kg_m3);
  $('diagnose-lumped').checked = false;
  ruleOutBoxes();
  simulateNow();
  mystery.open = true;
  mystery.revealed = false;
  $('mystery').hidden = false;
  $('mystery-guess').value = '';
  $('mystery-guess').disabled = false;
  $('mystery-reveal').disabled = true;
  $('mystery-result').hidden = true;
  $('mystery-result').classList.remove('right', 'wrong');
  setText('mystery-conditions', '');
  setText('mystery-honesty', '');
  document.documentElement.dataset.mystery = 'open';
  importBytes(new TextEncoder().encode(r.csv), r.name, {}, true);
  status(`Mystery measurement loaded (${r.rows} samples); its plate is in the model form. Guess, then reveal.`);
});
$('mystery-guess').addEventListener('change', (e) => { $('mystery-reveal').disabled = !e.target.value || mystery.revealed; });
$('mystery-reveal').addEventListener('click', async () => {
  const guess = $('mystery-guess').value;
  if (!guess || !mystery.open) return;
  $('mystery-reveal').disabled = true;
  $('mystery-guess').disabled = true;
  mystery.revealed = true;
  const view = await runDiagnosis();
  if (!view || !mystery.open) {
    mystery.revealed = false;
    $('mystery-guess').disabled = false;
    $('mystery-reveal').disabled = false;
    return;
  }
  const r = session.mystery_reveal(guess);
  const box = $('mystery-result');
  box.hidden = false;
  box.textContent = r.summary;
  box.classList.toggle('right', r.guess_right);
  box.classList.toggle('wrong', !r.guess_right);
  setText('mystery-honesty', r.honesty);
  setText('mystery-conditions', r.conditions);
  document.documentElement.dataset.mystery = 'revealed';
  updateDiagnoseButton();
});

// ---- (b, c) sweep -----------------------------------------------------------------------------
const grid = (a, b, n) => Array.from({ length: n }, (_, i) => (n === 1 ? a : a + ((b - a) * i) / (n - 1)));
let sweepBest = null;
$('sweep-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  const f = e.target.elements;
  const num = (k) => f[k].valueAsNumber;
  const n = Math.round(num('n'));
  if (![num('b0'), num('b1'), num('c0'), num('c1'), num('settle')].every(Number.isFinite) || !(n >= 2 && n <= 40)) {
    return status('Sweep: fill in every range (numbers) and a grid of 2 to 40 points.', 'error');
  }
  const b = grid(num('b0'), num('b1'), n), c = grid(num('c0'), num('c1'), n);
  const bar = $('sweep-progress');
  bar.hidden = false;
  bar.value = 0;
  $('sweep-run').disabled = true;
  await workReady;
  try {
    const r = await work.run('sweep', { query: session.query(), b, c, settle: num('settle'), dtOut: 0.01 }, (done, total) => { bar.value = done / total; });
    const best = session.set_sweep(b, c, r.power);
    plots.redraw(['heat']);
    sweepBest = best;
    $('sweep-summary').textContent = best
      ? `Best on the grid: b = ${best.b.toPrecision(3)} N·m·s/rad, c = ${best.c.toPrecision(3)} N·m/rad, mean power ${best.mean_power_w.toPrecision(3)} W (${n * n} runs in ${(r.ms / 1000).toFixed(1)} s, ${work.mode}).`
      : 'No grid point gave a finite power.';
    $('sweep-apply').hidden = !best;
    status(`Sweep done: ${n * n} simulations in ${(r.ms / 1000).toFixed(1)} s.`);
  } catch (err) {
    status(`Sweep: ${errorText(err)}`, 'error');
  } finally {
    bar.hidden = true;
    $('sweep-run').disabled = false;
  }
});
{
  const apply = document.createElement('button');
  apply.type = 'button';
  apply.id = 'sweep-apply';
  apply.hidden = true;
  apply.textContent = 'Use the best b and c';
  apply.addEventListener('click', () => {
    if (!sweepBest) return;
    form.elements.b.value = String(+sweepBest.b.toPrecision(4));
    form.elements.c.value = String(+sweepBest.c.toPrecision(4));
    simulateNow();
  });
  $('sweep-form').append(apply);
}

// ---- start ------------------------------------------------------------------------------------
$('version').textContent = version();
simulateNow({ force: true });
if (urlMessage) status(urlMessage, 'error');
plots.redraw(['compare', 'residual', 'heat', ...DIAG_CHARTS]);
requestAnimationFrame(frame);
document.documentElement.dataset.ready = 'true';
// For tests/e2e/perf.mjs: module start to interactive, and navigation start to interactive, ms.
globalThis.__pendulumStartMs = performance.now() - t0;
globalThis.__pendulumReadyAt = performance.now();
