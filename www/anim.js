// The plate, drawn to scale on a 2D canvas at the current time of the simulation:
// pivot, plate of length L at angle φ, a fading trace of the tip, flow arrows whose length follows
// V0(t), and a spring / generator glyph when c > 0 / b > 0. Backing store sized ×devicePixelRatio.

const TRACE_S = 1.5; // seconds of tip trace

export class PlateView {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.run = null;
  }

  /** run: { t, phi (rad), v0 (Float64Array), length_m, spring, damper, vmax } */
  setRun(run) {
    this.run = run;
  }

  /** Matches the backing store to the CSS size × dpr; returns true if it changed. */
  resize() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(this.canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(this.canvas.clientHeight * dpr));
    if (this.canvas.width === w && this.canvas.height === h) return false;
    this.canvas.width = w;
    this.canvas.height = h;
    return true;
  }

  /** Index i with t[i] <= time < t[i+1] and the fraction between them. */
  locate(time) {
    const t = this.run.t;
    const n = t.length;
    if (time <= t[0]) return [0, 0];
    if (time >= t[n - 1]) return [n - 2, 1];
    const dt = (t[n - 1] - t[0]) / (n - 1);
    let i = Math.min(n - 2, Math.max(0, Math.floor((time - t[0]) / dt)));
    while (i > 0 && t[i] > time) i--;
    while (i < n - 2 && t[i + 1] <= time) i++;
    return [i, (time - t[i]) / (t[i + 1] - t[i])];
  }

  at(arr, time) {
    const [i, f] = this.locate(time);
    return arr[i] + f * (arr[i + 1] - arr[i]);
  }

  draw(time) {
    const { canvas, ctx, run } = this;
    const dpr = window.devicePixelRatio || 1;
    const W = canvas.width / dpr, H = canvas.height / dpr;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#fbfcfe';
    ctx.fillRect(0, 0, W, H);
    if (!run || run.t.length < 2) return;

    // Scale: the plate swings through at most a circle of radius L about the pivot.
    const L = run.length_m;
    const px = Math.min(W * 0.42, H * 0.62) / L; // pixels per metre
    const pivot = [W / 2, H * 0.3];
    const tip = (phi) => [pivot[0] + L * px * Math.sin(phi), pivot[1] + L * px * Math.cos(phi)];
    const phi = this.at(run.phi, time);
    const v0 = this.at(run.v0, time);

    this.drawFlow(W, H, v0, run.vmax, time);
    this.drawScale(W, H, px);

    // Tip trace: the last TRACE_S seconds, fading.
    const [i1] = this.locate(time);
    const step = Math.max(1, Math.round((run.t.length - 1) / (run.t[run.t.length - 1] - run.t[0]) / 120));
    const i0 = this.locate(time - TRACE_S)[0];
    let prev = null;
    ctx.lineWidth = 2;
    ctx.lineCap = 'round';
    for (let i = i0; i <= i1; i += step) {
      const p = tip(run.phi[i]);
      if (prev) {
        const age = (time - run.t[i]) / TRACE_S;
        ctx.strokeStyle = `rgba(214, 39, 40, ${Math.max(0, 0.7 * (1 - age)).toFixed(3)})`;
        ctx.beginPath();
        ctx.moveTo(prev[0], prev[1]);
        ctx.lineTo(p[0], p[1]);
        ctx.stroke();
      }
      prev = p;
    }

    // Support beam, generator and spring at the pivot.
    ctx.fillStyle = '#555';
    ctx.fillRect(pivot[0] - 60, pivot[1] - 12, 120, 6);
    if (run.damper > 0) this.drawGenerator(pivot, phi);
    if (run.spring > 0) this.drawSpring(pivot, phi);

    // The plate, seen edge-on: a thick bar from the pivot to the tip.
    const t = tip(phi);
    ctx.strokeStyle = '#1f77b4';
    ctx.lineWidth = Math.max(4, 0.012 * L * px);
    ctx.lineCap = 'butt';
    ctx.beginPath();
    ctx.moveTo(pivot[0], pivot[1]);
    ctx.lineTo(t[0], t[1]);
    ctx.stroke();
    ctx.fillStyle = '#222';
    ctx.beginPath();
    ctx.arc(pivot[0], pivot[1], 5, 0, 2 * Math.PI);
    ctx.fill();

    // Read-out.
    ctx.fillStyle = '#222';
    ctx.font = '14px "DejaVu Sans", system-ui, sans-serif';
    ctx.textAlign = 'left';
    ctx.textBaseline = 'top';
    const deg = (phi * 180) / Math.PI;
    ctx.fillText(`t = ${time.toFixed(2)} s   φ = ${deg.toFixed(1)}°   V0 = ${v0.toFixed(2)} m/s`, 10, 8);
  }

  /** Arrows along +x on the left, their length proportional to V0(t) / max |V0|. */
  drawFlow(W, H, v0, vmax, time) {
    if (!(vmax > 0)) return;
    const ctx = this.ctx;
    const frac = v0 / vmax;
    const maxLen = W * 0.16;
    ctx.strokeStyle = 'rgba(44, 160, 44, 0.85)';
    ctx.fillStyle = 'rgba(44, 160, 44, 0.85)';
    ctx.lineWidth = 2.5;
    const rows = 5;
    for (let k = 0; k < rows; k++) {
      const y = H * (0.3 + (0.5 * k) / (rows - 1));
      const x0 = W * 0.04 + ((time * 20 * frac + k * 13) % 12);
      const len = maxLen * frac;
      if (Math.abs(len) < 1) continue;
      const x1 = x0 + len;
      ctx.beginPath();
      ctx.moveTo(x0, y);
      ctx.lineTo(x1, y);
      ctx.stroke();
      const d = Math.sign(len) * 8;
      ctx.beginPath();
      ctx.moveTo(x1 + d, y);
      ctx.lineTo(x1 - d * 0.2, y - 5);
      ctx.lineTo(x1 - d * 0.2, y + 5);
      ctx.closePath();
      ctx.fill();
    }
    ctx.font = '12px "DejaVu Sans", system-ui, sans-serif';
    ctx.textAlign = 'left';
    ctx.textBaseline = 'bottom';
    ctx.fillText('flow', W * 0.04, H * 0.3 - 8);
  }

  /** A scale bar of a round length, bottom right: makes "to scale" checkable. */
  drawScale(W, H, px) {
    const ctx = this.ctx;
    const target = (W * 0.18) / px;
    const p = 10 ** Math.floor(Math.log10(target));
    const len = [1, 2, 5].map((m) => m * p).filter((v) => v <= target).pop() ?? p;
    const x = W - 12 - len * px - 50, y = H - 14;
    ctx.strokeStyle = '#333';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(x, y - 5); ctx.lineTo(x, y); ctx.lineTo(x + len * px, y); ctx.lineTo(x + len * px, y - 5);
    ctx.stroke();
    ctx.fillStyle = '#333';
    ctx.font = '12px "DejaVu Sans", system-ui, sans-serif';
    ctx.textAlign = 'left';
    ctx.textBaseline = 'bottom';
    const label = len >= 1 ? `${len} m` : len >= 0.01 ? `${+(len * 100).toFixed(3)} cm` : `${+(len * 1000).toFixed(3)} mm`;
    ctx.fillText(label, x + len * px + 6, y + 4);
  }

  /** Generator: a disc on the axle with a G, and a rotating mark. */
  drawGenerator(pivot, phi) {
    const ctx = this.ctx;
    ctx.fillStyle = '#ffe9cc';
    ctx.strokeStyle = '#ff7f0e';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.arc(pivot[0], pivot[1], 20, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(pivot[0], pivot[1]);
    ctx.lineTo(pivot[0] + 20 * Math.sin(phi + Math.PI / 2), pivot[1] + 20 * Math.cos(phi + Math.PI / 2));
    ctx.stroke();
    ctx.fillStyle = '#a65200';
    ctx.font = 'bold 12px "DejaVu Sans", system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.fillText('G', pivot[0] - 30, pivot[1] + 2);
  }

  /** Torsion spring: a spiral about the pivot that winds with φ. */
  drawSpring(pivot, phi) {
    const ctx = this.ctx;
    ctx.strokeStyle = '#9467bd';
    ctx.lineWidth = 1.8;
    ctx.beginPath();
    const turns = 2.5;
    for (let k = 0; k <= 120; k++) {
      const s = k / 120;
      const a = s * turns * 2 * Math.PI + phi * s;
      const r = 8 + 20 * s;
      const x = pivot[0] + r * Math.sin(a), y = pivot[1] + r * Math.cos(a);
      if (k === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    }
    ctx.stroke();
  }
}
