// Model settings: the form <-> the URL-form query string that the Rust core parses and validates
// (bindings/src/settings.rs). JS only composes and splits the text; ranges are checked in Rust.
//
// Plain fields are inputs named like their query key (L, B, m, …). The flow and control law are
// written as the core's spec strings (`harmonic:mean=10,amp=1,omega=1.12,phase=0`), their fields
// generated from the tables below; effects as repeated `effect=name=value`.

/** Flow profiles: spec keys with label, unit, range and default (ranges as in the core). */
export const FLOW_FIELDS = {
  still: [],
  constant: [['v', 'V, speed', 'm/s', -500, 500, 0.1, 5]],
  harmonic: [
    ['mean', 'V̄, mean speed', 'm/s', -500, 500, 0.1, 10], ['amp', 'a, relative amplitude', '1', -100, 100, 0.01, 1],
    ['omega', 'ω, angular frequency', 'rad/s', 0, 10000, 0.01, 1.12], ['phase', 'ϕ, phase', 'rad', -1000, 1000, 0.01, 0],
  ],
  decaying: [
    ['mean', 'V̄, initial mean speed', 'm/s', -500, 500, 0.1, 10], ['amp', 'a, relative amplitude', '1', -100, 100, 0.01, 1],
    ['omega', 'ω, angular frequency', 'rad/s', 0, 10000, 0.01, 1.12], ['phase', 'ϕ, phase', 'rad', -1000, 1000, 0.01, 0],
    ['tau', 'τ, decay time', 's', 1e-9, 1e9, 0.1, 15],
  ],
  pulse: [
    ['base', 'speed between pulses', 'm/s', -500, 500, 0.1, 0], ['peak', 'speed in a pulse', 'm/s', -500, 500, 0.1, 10],
    ['start', 'first pulse at', 's', -1e9, 1e9, 0.1, 1], ['width', 'pulse width', 's', 1e-9, 1e9, 0.1, 1],
    ['period', 'period (0: one pulse)', 's', 0, 1e9, 0.1, 4], ['count', 'pulses (0: unlimited)', '1', 0, 1e6, 1, 0],
    ['rise', 'edge time (0: sharp)', 's', 0, 1e9, 0.01, 0.2],
  ],
  poly: [
    ['mean', 'V̄, mean speed', 'm/s', -500, 500, 0.1, 8],
    ['amps', 'A_k, amplitudes (a;b;…)', 'm/s', null, null, null, '4;2'],
    ['omegas', 'ω_k, angular frequencies', 'rad/s', null, null, null, '1.12;2.9'],
    ['phases', 'ϕ_k, phases', 'rad', null, null, null, '0;1'],
  ],
  table: [
    ['t', 'times (t1;t2;…)', 's', null, null, null, '0;5;10'],
    ['v', 'speeds (v1;v2;…)', 'm/s', null, null, null, '0;10;0'],
  ],
};

/** Control laws: spec keys (a `signal` select for the perforated plate). */
export const CONTROL_FIELDS = {
  constant: [],
  omega: 'switched', phi_omega: 'switched', omega_vn: 'switched',
  perforated: [
    ['signal', 'switching signal', '', ['omega', 'phi_omega', 'omega_vn'], null, null, 'omega'],
    ['area_on', 'area while s > 0', 'fraction of B', 0, 1, 0.05, 1], ['area_off', 'area while s < 0', 'fraction of B', 0, 1, 0.05, 0.5],
  ],
};
const SWITCHED = [
  ['b_on', 'b while s > 0 (empty: b)', 'N·m·s/rad', 0, 1000, 0.001, ''], ['b_off', 'b while s < 0', 'N·m·s/rad', 0, 1000, 0.001, 0],
  ['area_on', 'area while s > 0', 'fraction of B', 0, 1, 0.05, 1], ['area_off', 'area while s < 0', 'fraction of B', 0, 1, 0.05, 1],
];
const controlFields = (kind) => (CONTROL_FIELDS[kind] === 'switched' ? SWITCHED : CONTROL_FIELDS[kind] ?? []);

/** Unmodelled effects, in pendulum::model::Effect::ALL order: the wasm's `effect_table()` rows
 * `{ name, label, unit, min, max, step, neutral, sensor }` (values in CLI units), set once after init. */
export let EFFECTS = [];
export function setEffects(rows) {
  EFFECTS = rows;
}
/** An effect's field; an effect that shows in one kind of record only (a sensor's own term, or a
 * motion only a camera's angle shows, such as a conical swing) says which, e.g. "(angle records)". */
function effectField({ name, label, unit, min, max, step, neutral, sensor }) {
  const lab = field('effect', [name, label, unit, min, max, step, neutral]);
  if (sensor) {
    const note = Object.assign(document.createElement('span'), { className: 'muted', textContent: `(${sensor} records) ` });
    lab.insertBefore(note, lab.querySelector('.unit, input'));
  }
  return lab;
}

/** One labelled input (number, text for lists, or select for a list of choices). */
function field(prefix, [key, label, unit, min, max, step, def]) {
  const lab = document.createElement('label');
  lab.append(label + ' ');
  if (unit) {
    const u = document.createElement('span');
    u.className = 'unit';
    u.textContent = `[${unit}]`;
    lab.append(u);
  }
  let input;
  if (Array.isArray(min)) {
    input = document.createElement('select');
    for (const o of min) input.append(new Option(o, o));
  } else {
    input = document.createElement('input');
    if (min === null) {
      input.type = 'text';
      input.spellcheck = false;
    } else {
      Object.assign(input, { type: 'number', min: String(min), max: String(max), step: String(step) });
    }
  }
  input.name = `${prefix}.${key}`;
  input.value = String(def);
  input.dataset.default = String(def);
  lab.append(input);
  return lab;
}

/** (Re)builds the fields of the chosen flow / control kind; keeps values typed for the same key. */
export function buildFields(form) {
  for (const [what, table] of [['flow', (k) => FLOW_FIELDS[k] ?? []], ['control', controlFields]]) {
    const box = form.querySelector(`#${what}-fields`);
    const kind = form.elements[`${what}.kind`].value;
    if (box.dataset.kind === kind) continue;
    const old = Object.fromEntries([...box.querySelectorAll('input,select')].map((i) => [i.name, i.value]));
    box.replaceChildren(...table(kind).map((f) => field(what, f)));
    for (const i of box.querySelectorAll('input,select')) if (i.name in old) i.value = old[i.name];
    box.dataset.kind = kind;
  }
  const fx = form.querySelector('#effect-fields');
  if (!fx.childElementCount) fx.replaceChildren(...EFFECTS.map(effectField));
}

const PLAIN = ['L', 'B', 'm', 'rho', 'C', 'g', 'phi0', 'omega0', 't_end', 'dt', 'rtol', 'c', 'b', 'torque', 'cref'];

/** The form as a query string (`L=…&flow=kind:k=v,…&effect=name=value`). */
export function formToQuery(form) {
  const el = form.elements;
  const q = [];
  const put = (k, v) => q.push(`${k}=${encode(v)}`);
  for (const k of PLAIN) if (el[k]) put(k, el[k].value.trim());
  for (const what of ['flow', 'control']) {
    const kind = el[`${what}.kind`].value;
    const kv = [...form.querySelectorAll(`#${what}-fields input, #${what}-fields select`)]
      .filter((i) => i.value.trim() !== '')
      .map((i) => `${i.name.slice(what.length + 1)}=${i.value.trim()}`);
    put(what, kv.length ? `${kind}:${kv.join(',')}` : kind);
  }
  for (const { name, neutral } of EFFECTS) {
    const v = el[`effect.${name}`].value.trim();
    if (v !== '' && Number(v) !== neutral) put('effect', `${name}=${v}`);
  }
  return q.join('&');
}

// Keep the spec punctuation (: , ; =) readable; escape what would break a query.
const encode = (v) => encodeURIComponent(v).replace(/%3A/g, ':').replace(/%2C/g, ',').replace(/%3B/g, ';').replace(/%3D/g, '=');

/** Splits `kind:k=v,k=v` into [kind, {k: v}]. */
export function parseSpec(spec) {
  const i = spec.indexOf(':');
  const kind = (i < 0 ? spec : spec.slice(0, i)).trim();
  const kv = {};
  if (i >= 0) for (const item of spec.slice(i + 1).split(',')) {
    const j = item.indexOf('=');
    if (j > 0) kv[item.slice(0, j).trim()] = item.slice(j + 1).trim();
  }
  return [kind, kv];
}

/** Fills the form from a canonical query (as returned by the core, so every key is present). */
export function queryToForm(form, query) {
  const p = new URLSearchParams(query);
  const el = form.elements;
  for (const k of PLAIN) if (el[k]) el[k].value = p.get(k) ?? '';
  for (const what of ['flow', 'control']) {
    const [kind, kv] = parseSpec(p.get(what) ?? '');
    el[`${what}.kind`].value = kind;
    buildFields(form);
    for (const i of form.querySelectorAll(`#${what}-fields input, #${what}-fields select`)) {
      const key = i.name.slice(what.length + 1);
      i.value = key in kv ? kv[key] : i.dataset.default;
    }
  }
  const fx = Object.fromEntries(p.getAll('effect').map((e) => parseSpec(`x:${e}`)[1]).flatMap(Object.entries));
  for (const { name, neutral } of EFFECTS) el[`effect.${name}`].value = fx[name] ?? String(neutral);
}

/** The form element a settings key belongs to (for marking an error). */
export function inputFor(form, key) {
  if (key === 'flow') return form.querySelector('#flow-fields input, #flow-kind');
  if (key === 'control') return form.querySelector('#control-kind');
  if (key === 'effect') return form.querySelector('#effect-fields input');
  return form.elements[key] ?? null;
}
