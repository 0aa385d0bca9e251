// The video panel (issue 15): a dropped video -> the first frame -> a click on the bob (and
// optionally the pivot) -> tracking in the video worker (www/video-worker.js, the Rust tracker)
// with progress, cancel and the track drawn live -> a scrubber over the tracked video with lost
// and doubtful frames marked -> φ(t) handed to the page as a record (the same import as a CSV),
// and the track exported as CSV. Loaded by main.js only when a video is dropped.
import { download } from './plots.js';

const $ = (id) => document.getElementById(id);
const html = document.documentElement;

/** True when the file is a video: by its first bytes (MP4/MOV `ftyp`/`moov`/`mdat` box, the
 * EBML magic of WebM/Matroska), else by its type or extension (so a file named .mp4 that is not
 * a video still comes here and gets a clear message). */
export function isVideo(file, head) {
  const box = String.fromCharCode(...head.subarray(4, 8));
  if (['ftyp', 'moov', 'mdat', 'wide', 'free'].includes(box)) return true;
  if (head[0] === 0x1a && head[1] === 0x45 && head[2] === 0xdf && head[3] === 0xa3) return true;
  return file.type.startsWith('video/') || /\.(mp4|m4v|mov|webm|mkv|3gp)$/i.test(file.name);
}

const bundle = globalThis.PENDULUM_BUNDLE;
let panel = null;

/** Opens `file` in the video panel; `onRecord(bytes, name)` imports the tracked φ(t). */
export async function openVideo(file, { onRecord, status }) {
  panel ??= new VideoPanel(onRecord, status);
  await panel.open(file);
}

class VideoPanel {
  constructor(onRecord, status) {
    this.onRecord = onRecord;
    this.status = status;
    this.worker = null;
    this.meta = null;
    this.first = null; // the first frame's ImageBitmap
    this.shown = null; // the bitmap on the canvas
    this.bob = null;
    this.pivot = null;
    this.scale = []; // up to two clicks: the ends of a segment of known length
    this.live = []; // points seen while tracking
    this.track = null;
    this.scrubWanted = null;
    this.scrubBusy = false;
    this.canvas = $('video-canvas');
    this.canvas.addEventListener('click', (e) => this.click(e));
    // In scale mode a drag along the ruler (or the string) sets both ends at once.
    this.canvas.addEventListener('pointerdown', (e) => this.dragStart(e));
    this.canvas.addEventListener('pointermove', (e) => this.dragMove(e));
    $('video-track').addEventListener('click', () => this.startTracking());
    $('video-cancel').addEventListener('click', () => this.worker?.postMessage({ type: 'cancel' }));
    $('video-scrub').addEventListener('input', (e) => this.scrub(Number(e.target.value)));
    // A click on the quality strip goes to that frame (to look at a lost or doubtful one).
    $('video-quality').addEventListener('click', (e) => {
      if (!this.track) return;
      const r = e.currentTarget.getBoundingClientRect();
      const i = Math.min(this.track.t_s.length - 1, Math.max(0, Math.floor(((e.clientX - r.left) / r.width) * this.track.t_s.length)));
      $('video-scrub').value = String(i);
      this.scrub(i);
    });
    $('video-export').addEventListener('click', () => this.export());
    $('video-scale-m').addEventListener('input', () => { this.marks(); this.length(); });
    $('video-use-length').addEventListener('click', () => this.useLength());
  }

  async startWorker() {
    if (this.worker) return;
    const spec = bundle?.video
      ? { url: bundle.video.workerUrl(), wasm: bundle.video.wasmBytes() }
      : { url: new URL('./video-worker.js', import.meta.url), wasm: new URL('./pkg-video/pendulum_video_bg.wasm', import.meta.url).href };
    const w = new Worker(spec.url);
    await new Promise((resolve, reject) => {
      w.onmessage = (e) => (e.data.type === 'ready' ? resolve() : reject(new Error(e.data.message)));
      w.onerror = (e) => { e.preventDefault?.(); reject(new Error(e.message || 'the video worker failed to load')); };
      w.postMessage({ type: 'init', wasm: spec.wasm });
    });
    w.onmessage = (e) => this.receive(e.data);
    this.worker = w;
  }

  async open(file) {
    $('video').hidden = false;
    this.error('');
    $('video-summary').textContent = '';
    $('video-info').textContent = `Reading ${file.name}…`;
    html.dataset.video = 'opening';
    try {
      await this.startWorker();
    } catch (e) {
      return this.error(`The video part of the page could not start: ${e.message}.`, 'failed');
    }
    this.file = file;
    this.worker.postMessage({ type: 'open', file });
  }

  error(text, state) {
    $('video-error').textContent = text;
    if (state) {
      html.dataset.video = state;
      if (!this.meta) $('video-info').textContent = '';
      this.status(text, 'error');
    }
  }

  receive(m) {
    if (m.type === 'opened') return this.opened(m.meta, m.bitmap);
    if (m.type === 'progress') return this.progress(m);
    if (m.type === 'tracked') {
      html.dataset.videoWasmMemory = String(m.wasmMemoryBytes ?? '');
      return this.tracked(m.track);
    }
    if (m.type === 'cancelled') {
      this.busy(false);
      $('video-eta').textContent = `Cancelled after ${m.done} frames; nothing was imported.`;
      html.dataset.video = 'cancelled';
      return;
    }
    if (m.type === 'frame') return this.frameShown(m.t_s, m.bitmap);
    if (m.type === 'error') {
      if (m.stage === 'track') this.busy(false);
      const keep = this.meta && m.stage === 'open' ? ` The video shown before (${this.meta.name}) stays.` : '';
      const what = m.stage === 'open' ? `Could not open ${this.file?.name ?? 'the video'}` : m.stage === 'track' ? 'Tracking failed' : 'Video';
      this.error(`${what}: ${m.message}.${keep} Nothing else on the page changed.`, m.stage === 'open' ? 'unreadable' : 'failed');
    }
  }

  opened(meta, bitmap) {
    this.meta = meta;
    this.first?.close();
    this.first = bitmap;
    this.bob = this.pivot = this.track = null;
    this.scale = [];
    this.live = [];
    $('video-length').hidden = true;
    $('video-scrubber').hidden = true;
    $('video-track').disabled = true;
    const rot = meta.rotation ? `, shown rotated ${meta.rotation}°` : '';
    $('video-info').textContent = `${meta.name}: ${meta.container}, ${meta.codec}, ${meta.width} × ${meta.height} px${rot}, ` +
      `${meta.frames.toLocaleString('en')} frames, ${meta.duration_s.toFixed(2)} s (${meta.fps.toFixed(2)} fps on average).`;
    $('video-body').hidden = false;
    this.canvas.width = meta.width;
    this.canvas.height = meta.height;
    this.show(bitmap);
    this.marks();
    html.dataset.video = 'opened';
    this.status(`Opened ${meta.name}: click the bob in the first frame, then press Track.`);
  }

  /** The pointer's position in frame pixels. */
  at(e) {
    const r = this.canvas.getBoundingClientRect();
    return [((e.clientX - r.left) * this.canvas.width) / r.width, ((e.clientY - r.top) * this.canvas.height) / r.height];
  }

  mode() {
    return document.querySelector('input[name="video-click"]:checked')?.value;
  }

  dragStart(e) {
    if (!this.meta || html.dataset.video === 'tracking' || this.mode() !== 'scale') return;
    this.drag = { from: this.at(e), moved: false };
  }

  dragMove(e) {
    if (!this.drag || !(e.buttons & 1)) return;
    const p = this.at(e);
    if (Math.hypot(p[0] - this.drag.from[0], p[1] - this.drag.from[1]) < 3) return;
    this.drag.moved = true;
    this.scale = [this.drag.from, p];
    this.show(this.first);
    this.marks();
  }

  click(e) {
    if (!this.meta || html.dataset.video === 'tracking') return;
    const drag = this.drag;
    this.drag = null;
    if (drag?.moved) return; // a drag set the scale; its release is no click
    const [x, y] = this.at(e);
    const which = this.mode();
    if (which === 'pivot') this.pivot = [x, y];
    else if (which === 'scale') this.scale = this.scale.length === 1 ? [this.scale[0], [x, y]] : [[x, y]];
    else this.bob = [x, y];
    this.track = null;
    $('video-scrubber').hidden = true;
    this.show(this.first);
    this.marks();
    $('video-track').disabled = !this.bob;
  }

  marks() {
    const f = (p) => `(${p[0].toFixed(1)}, ${p[1].toFixed(1)}) px`;
    const px = this.scalePx();
    const scale = this.scale.length === 1 ? 'scale: click its other end' : px ? `scale ${px.toFixed(1)} px` : null;
    $('video-marks').textContent = [this.bob && `bob ${f(this.bob)}`, this.pivot && `pivot ${f(this.pivot)}`, scale].filter(Boolean).join(', ');
  }

  /** The scale segment's length in px, or null. */
  scalePx() {
    if (this.scale.length !== 2) return null;
    const [[x0, y0], [x1, y1]] = this.scale;
    const d = Math.hypot(x1 - x0, y1 - y0);
    return d > 0 ? d : null;
  }

  /** The pendulum's length from the scale: pivot to the tracked point (the bob's centre, or the
   * plate's lower edge when that was clicked), in m; shown after tracking when a scale is set. */
  length() {
    const px = this.scalePx();
    const m = $('video-scale-m').valueAsNumber;
    const ok = this.track && px && m > 0 && Number.isFinite(this.track.radius_px);
    $('video-length').hidden = !ok;
    if (!ok) return;
    this.lengthM = (this.track.radius_px * m) / px;
    $('video-length-text').textContent = `Pivot to the tracked point: ${this.lengthM.toPrecision(4)} m ` +
      `(${this.track.radius_px.toFixed(1)} px at ${(m / px * 1000).toPrecision(4)} mm/px, from the scale of ${m} m over ${px.toFixed(1)} px). ` +
      'For a plate clicked at its lower edge and hung from its top edge this is its length L.';
  }

  useLength() {
    const input = document.querySelector('[name=L]');
    if (!input || !this.lengthM) return;
    input.value = this.lengthM.toPrecision(4);
    input.dispatchEvent(new Event('input', { bubbles: true }));
    input.dispatchEvent(new Event('change', { bubbles: true }));
    this.status(`L set to ${input.value} m from the video's scale.`);
  }

  busy(on) {
    $('video-track').disabled = on || !this.bob;
    $('video-cancel').hidden = !on;
    $('video-progress').hidden = !on;
  }

  startTracking() {
    if (!this.bob) return;
    this.live = [];
    this.liveCircle = null;
    this.track = null;
    this.t0 = performance.now();
    this.busy(true);
    $('video-progress').value = 0;
    $('video-eta').textContent = 'Tracking…';
    this.error('');
    html.dataset.video = 'tracking';
    this.worker.postMessage({ type: 'track', bob: this.bob, pivot: this.pivot });
  }

  progress(m) {
    const frac = m.total ? m.done / m.total : 0;
    $('video-progress').value = frac;
    const s = (performance.now() - this.t0) / 1000;
    const left = frac > 0 ? (s * (1 - frac)) / frac : NaN;
    $('video-eta').textContent = `${m.done.toLocaleString('en')} of ${m.total.toLocaleString('en')} frames` + (Number.isFinite(left) ? `, about ${Math.ceil(left)} s left` : '');
    if (m.point[2] > 0) this.live.push(m.point);
    if (m.circle) this.liveCircle = m.circle;
    if (m.bitmap) this.show(m.bitmap);
    else this.draw();
  }

  tracked(track) {
    this.busy(false);
    this.track = track;
    const s = ((performance.now() - this.t0) / 1000).toFixed(1);
    const n = track.t_s.length;
    const pivot = `pivot (${track.pivot_px[0].toFixed(1)}, ${track.pivot_px[1].toFixed(1)}) px ` +
      (track.pivot_fitted ? `fitted to the clean track (radius ${track.radius_px.toFixed(1)} px, scatter ${track.circle_rms_px.toFixed(2)} px RMS)` : `as clicked (radius ${track.radius_px.toFixed(1)} px)`);
    const clock = track.clock ? `Frame times from the container: ${track.clock.text}.` : `Frame clock: ${track.clock_error}.`;
    const shake = track.shaken_frames ? ` Camera shake undone in ${track.shaken_frames} frames (up to ${track.camera_shift_max_px.toFixed(1)} px).` : '';
    $('video-summary').textContent = `Tracked ${n.toLocaleString('en')} frames in ${s} s: ${track.lost} lost, ${track.doubtful} doubtful (quality below ${track.doubtful_below}); ${pivot}. ${clock}${shake}`;
    $('video-eta').textContent = `Done in ${s} s.`;
    const sc = $('video-scrub');
    sc.max = String(n - 1);
    sc.value = '0';
    $('video-scrubber').hidden = false;
    this.qualityStrip();
    this.show(this.first);
    this.frameIndex = 0;
    this.frameLabel(0);
    html.dataset.video = 'tracked';
    html.dataset.videoFrames = String(n);
    html.dataset.videoLost = String(track.lost);
    this.length();
    this.onRecord(new TextEncoder().encode(track.csv), `${this.meta.name} (tracked)`);
  }

  qualityStrip() {
    const c = $('video-quality');
    const q = this.track.quality;
    c.width = Math.min(q.length, 2000);
    c.height = 1;
    const g = c.getContext('2d');
    for (let i = 0; i < c.width; i++) {
      const a = Math.floor((i * q.length) / c.width), b = Math.max(a + 1, Math.floor(((i + 1) * q.length) / c.width));
      let worst = 1;
      for (let j = a; j < b; j++) worst = Math.min(worst, q[j]);
      g.fillStyle = worst === 0 ? '#c0392b' : worst < this.track.doubtful_below ? '#e6a23c' : '#9bc49b';
      g.fillRect(i, 0, 1, 1);
    }
  }

  frameLabel(i) {
    const t = this.track;
    const q = t.quality[i];
    const phi = t.phi_deg[i];
    $('video-frame').textContent = `#${i} t = ${t.t_s[i].toFixed(4)} s, ` + (q === 0 ? 'lost' : `φ = ${phi.toFixed(2)}°, quality ${q.toFixed(2)}`);
  }

  scrub(i) {
    if (!this.track) return;
    this.frameIndex = i;
    this.frameLabel(i);
    this.scrubWanted = this.track.t_s[i];
    this.requestFrame();
  }

  requestFrame() {
    if (this.scrubBusy || this.scrubWanted == null) return;
    this.scrubBusy = true;
    this.worker.postMessage({ type: 'frame', t_s: this.scrubWanted });
    this.scrubWanted = null;
  }

  frameShown(t, bitmap) {
    this.scrubBusy = false;
    this.show(bitmap);
    html.dataset.videoShown = String(t);
    this.requestFrame();
  }

  show(bitmap) {
    if (this.shown && this.shown !== this.first && this.shown !== bitmap) this.shown.close();
    this.shown = bitmap;
    this.draw();
  }

  /** The frame, then the track (the path, the current marker, the pivot and the fitted circle). */
  draw() {
    const g = this.canvas.getContext('2d');
    if (this.shown) g.drawImage(this.shown, 0, 0);
    const k = Math.max(1, this.canvas.width / 640);
    g.lineWidth = 1.5 * k;
    const t = this.track;
    const pts = t ? t.x_px.map((x, i) => [x, t.y_px[i], t.quality[i]]) : this.live;
    g.strokeStyle = 'rgba(255, 200, 0, 0.8)';
    g.beginPath();
    let pen = false;
    for (const [x, y, q] of pts) {
      if (!(q > 0) || x == null) { pen = false; continue; }
      pen ? g.lineTo(x, y) : g.moveTo(x, y);
      pen = true;
    }
    g.stroke();
    const ring = (p, r, colour) => {
      g.strokeStyle = colour;
      g.beginPath();
      g.arc(p[0], p[1], r, 0, 2 * Math.PI);
      g.stroke();
    };
    if (t) {
      ring(t.pivot_px, 4 * k, '#00e0ff');
      ring(t.pivot_px, t.radius_px, 'rgba(0, 224, 255, 0.5)');
      const i = this.frameIndex ?? 0;
      if (t.quality[i] > 0) ring([t.x_px[i], t.y_px[i]], 8 * k, t.quality[i] < t.doubtful_below ? '#e6a23c' : '#2ecc71');
    } else {
      const cur = this.live[this.live.length - 1] ?? this.bob;
      if (cur) ring(cur, 8 * k, '#2ecc71');
      if (this.pivot) ring(this.pivot, 4 * k, '#00e0ff');
      // While tracking: the circle fitted to the clean points so far (the pivot it implies).
      if (this.liveCircle && html.dataset.video === 'tracking') {
        const [cx, cy, r] = this.liveCircle;
        ring([cx, cy], 4 * k, 'rgba(0, 224, 255, 0.8)');
        ring([cx, cy], r, 'rgba(0, 224, 255, 0.4)');
      }
    }
    if (this.scale.length) {
      g.strokeStyle = '#ff40c0';
      g.beginPath();
      g.moveTo(...this.scale[0]);
      g.lineTo(...(this.scale[1] ?? this.scale[0]));
      g.stroke();
      for (const p of this.scale) ring(p, 3 * k, '#ff40c0');
    }
  }

  export() {
    if (!this.track) return;
    const base = this.meta.name.replace(/\.[^.]+$/, '');
    download(new Blob([this.track.csv], { type: 'text/csv' }), `${base}-track.csv`);
  }
}
