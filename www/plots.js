// The charts: each <figure class="plot" data-chart="…"> holds a chart canvas, drawn by the Rust
// core (pendulum::plot via plotters-canvas) once per change, and a transparent overlay canvas on
// top on which the animation cursor is drawn every frame (cheap: a line or a dot).
// Both canvases have a backing store of CSS size × devicePixelRatio; Rust draws in backing pixels
// and returns each plot window's data-to-pixel mapping (its "layout").

export class Plots {
  constructor(session, figures, onError) {
    this.session = session;
    this.onError = onError;
    this.charts = new Map();
    for (const fig of figures) {
      const entry = { fig, chart: fig.querySelector('canvas.chart'), overlay: fig.querySelector('canvas.overlay'), layouts: [], cursorKey: '' };
      this.charts.set(fig.dataset.chart, entry);
      fig.querySelector('button.png')?.addEventListener('click', () => this.png(fig.dataset.chart));
    }
    this.pending = new Set();
    const ro = new ResizeObserver((entries) => {
      for (const e of entries) this.pending.add(e.target.closest('figure').dataset.chart);
      clearTimeout(this.resizeTimer);
      this.resizeTimer = setTimeout(() => this.redraw([...this.pending]), 120);
    });
    for (const { fig } of this.charts.values()) ro.observe(fig.querySelector('.layer'));
  }

  /** Redraws everything when devicePixelRatio changed (window moved to another screen, zoom)
   * without a change of CSS size; called every frame, costs one comparison. */
  checkDpr() {
    const dpr = window.devicePixelRatio || 1;
    if (this.dpr !== undefined && dpr !== this.dpr) this.redraw();
    this.dpr = dpr;
  }

  /** Sizes the backing stores; returns the dpr used. */
  size(entry) {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(entry.chart.clientWidth * dpr));
    const h = Math.max(1, Math.round(entry.chart.clientHeight * dpr));
    for (const c of [entry.chart, entry.overlay]) {
      if (c.width !== w) c.width = w;
      if (c.height !== h) c.height = h;
    }
    return dpr;
  }

  /** Redraws the named charts (all when none given); returns the time taken, ms. */
  redraw(names = [...this.charts.keys()]) {
    const t0 = performance.now();
    for (const name of names) {
      const entry = this.charts.get(name);
      if (!entry) continue;
      this.pending.delete(name);
      const dpr = this.size(entry);
      try {
        entry.layouts = this.session.draw(entry.chart, name, dpr);
      } catch (e) {
        entry.layouts = [];
        this.onError(`Plot ${name}: ${e.message ?? e}`);
      }
      entry.cursorKey = '';
      entry.overlay.getContext('2d').clearRect(0, 0, entry.overlay.width, entry.overlay.height);
    }
    return performance.now() - t0;
  }

  /** Draws the animation cursor: a vertical line at time t on the time charts, a dot at (φ, φ̇)
   * on the phase portrait. Skips charts whose cursor did not move by a pixel. */
  cursor(t, phiDeg, omega) {
    for (const [name, entry] of this.charts) {
      if (!entry.layouts.length) continue;
      const ctx = entry.overlay.getContext('2d');
      if (name === 'phase') {
        const l = entry.layouts[0];
        const x = Math.round(l.left + ((phiDeg - l.x0) / (l.x1 - l.x0)) * (l.right - l.left));
        const y = Math.round(l.bottom - ((omega - l.y0) / (l.y1 - l.y0)) * (l.bottom - l.top));
        const key = `${x},${y}`;
        if (key === entry.cursorKey) continue;
        entry.cursorKey = key;
        ctx.clearRect(0, 0, entry.overlay.width, entry.overlay.height);
        const r = 5 * (window.devicePixelRatio || 1);
        ctx.fillStyle = 'rgba(214, 39, 40, 0.9)';
        ctx.strokeStyle = '#fff';
        ctx.lineWidth = r / 3;
        ctx.beginPath();
        ctx.arc(x, y, r, 0, 2 * Math.PI);
        ctx.fill();
        ctx.stroke();
      } else if (name === 'phi' || name === 'omega' || name === 'power') {
        const l0 = entry.layouts[0];
        const x = Math.round(l0.left + ((t - l0.x0) / (l0.x1 - l0.x0)) * (l0.right - l0.left)) + 0.5;
        const key = String(x);
        if (key === entry.cursorKey) continue;
        entry.cursorKey = key;
        ctx.clearRect(0, 0, entry.overlay.width, entry.overlay.height);
        ctx.strokeStyle = 'rgba(40, 40, 40, 0.85)';
        ctx.lineWidth = Math.max(1, Math.round(window.devicePixelRatio || 1));
        ctx.setLineDash([6, 4]);
        ctx.beginPath();
        for (const l of entry.layouts) {
          const xi = Math.round(l.left + ((t - l.x0) / (l.x1 - l.x0)) * (l.right - l.left)) + 0.5;
          if (xi < l.left || xi > l.right + 1) continue;
          ctx.moveTo(xi, l.top);
          ctx.lineTo(xi, l.bottom);
        }
        ctx.stroke();
        ctx.setLineDash([]);
      }
    }
  }

  /** Downloads chart `name` as PNG (the chart as drawn, at backing-store resolution). */
  png(name) {
    const entry = this.charts.get(name);
    entry.chart.toBlob((blob) => {
      if (blob) download(blob, `pendulum-${name}.png`);
      else this.onError(`Plot ${name}: the canvas could not be encoded as PNG`);
    }, 'image/png');
  }
}

/** Saves a Blob as a file through a temporary object URL (nothing leaves the machine). */
export function download(blob, filename) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}
