// Helpers of the video e2e tests and the video benchmark (tests/e2e/video.test.mjs,
// tests/e2e/perf-video.mjs): synthetic videos made in the page (the core's renderer, WebCodecs'
// encoder, mediabunny's muxers), the panel's states, clicks on the frame, and errors vs the truth.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdir, readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { ROOT, text, attr } from './helpers.mjs';

const MUX = join(ROOT, 'out', 'e2e', 'mux.js');

/** Bundles the test-only muxers (tests/e2e/video/mux-entry.js) into out/e2e/mux.js, once per run. */
let built = null;
export const buildMux = () => (built ??= bundleMux());
async function bundleMux() {
  await mkdir(join(ROOT, 'out', 'e2e'), { recursive: true });
  execFileSync(join(ROOT, 'node_modules', '.bin', 'esbuild'), [
    join(ROOT, 'tests', 'e2e', 'video', 'mux-entry.js'), '--bundle', '--minify', '--format=iife', '--global-name=MB',
    '--log-level=warning', `--outfile=${MUX}`,
  ]);
}

/** Drops the file (bytes `buffer`) on the page's file input. */
export const drop = (page, name, buffer, mimeType = 'video/mp4') => page.setInputFiles('#file', { name, mimeType, buffer });

/** In a served page: renders the synthetic swing, encodes and muxes it. Returns { truth (CSV
 * text), buffer (the file's bytes), size, encodeMs }. */
export async function makeSynthetic(page, o) {
  await buildMux();
  if (await page.evaluate(() => typeof MB === 'undefined')) {
    await page.addScriptTag({ url: '/out/e2e/mux.js' });
    await page.addScriptTag({ url: '/www/pkg-video/pendulum_video.js' });
  }
  const video = await page.evaluate(async (o) => {
    /* global wasm_bindgen, MB */
    await wasm_bindgen({ module_or_path: '/www/pkg-video/pendulum_video_bg.wasm' });
    const v = o.blind
      ? wasm_bindgen.SyntheticVideo.blind(BigInt(o.blind.seed), o.blind.index, o.width, o.height, o.fps, o.blind.heldS)
      : new wasm_bindgen.SyntheticVideo(o.width, o.height, o.fps, o.seconds, BigInt(o.seed), o.noise ?? 2, o.flicker ?? 0, o.tilt ?? 0, o.handStart ?? 0, o.handEnd ?? 0, o.tFirst ?? 0, o.shake ?? 0);
    const formats = { mp4: MB.Mp4OutputFormat, mov: MB.MovOutputFormat, webm: MB.WebMOutputFormat, mkv: MB.MkvOutputFormat };
    const output = new MB.Output({ format: new formats[o.container](), target: new MB.BufferTarget() });
    const source = new MB.EncodedVideoPacketSource(o.codec);
    output.addVideoTrack(source, { frameRate: o.fps });
    await output.start();
    const chunks = [];
    let fail = null;
    const enc = new VideoEncoder({ output: (chunk, meta) => chunks.push([chunk, meta]), error: (e) => { fail = e; } });
    const config = { codec: o.codecString, width: o.width, height: o.height, bitrate: o.bitrate ?? 8e6, framerate: o.fps };
    if (o.codec === 'avc') config.avc = { format: 'avc' };
    const support = await VideoEncoder.isConfigSupported(config);
    if (!support.supported) throw new Error(`this Chromium cannot encode ${o.codecString}`);
    enc.configure(config);
    const t0 = performance.now();
    const shift = o.timeShift ?? 0; // container time = render time + shift (no negative times in a file)
    const skip = new Set(o.skip ?? []); // frames left out of the file: a camera dropping them
    for (let i = 0; i < v.frames(); i++) {
      if (skip.has(i)) continue;
      const data = v.frame_i420(i);
      const frame = new VideoFrame(data, { format: 'I420', codedWidth: o.width, codedHeight: o.height, timestamp: Math.round((v.time_s(i) + shift) * 1e6), duration: Math.round(1e6 / o.fps) });
      enc.encode(frame, { keyFrame: i % 60 === 0 });
      frame.close();
      while (enc.encodeQueueSize > 8) await new Promise((r) => setTimeout(r, 1));
      if (fail) throw fail;
    }
    await enc.flush();
    enc.close();
    for (const [chunk, meta] of chunks) await source.add(MB.EncodedPacket.fromEncodedChunk(chunk), meta);
    await output.finalize();
    const encodeMs = performance.now() - t0;
    const bytes = new Uint8Array(output.target.buffer);
    let bin = '';
    for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
    return { truth: v.truth_csv(), b64: btoa(bin), size: bytes.length, encodeMs, geometry: Array.from(v.geometry()), hidden: v.truth() };
  }, o);
  return { ...video, buffer: Buffer.from(video.b64, 'base64') };
}

export const parse = (csv) => {
  const [head, ...rows] = csv.trim().split('\n');
  const cols = head.split(',');
  return rows.map((r) => Object.fromEntries(r.split(',').map((v, i) => [cols[i], Number(v)])));
};

/** Waits for data-video to be one of `states`; returns it. */
export async function videoState(page, states, timeout = 60_000) {
  await page.waitForFunction((s) => s.includes(document.documentElement.dataset.video), states, { timeout });
  return attr(page, 'video');
}

/** Clicks the canvas at frame pixel (x, y). */
export async function clickFrame(page, x, y) {
  const box = await page.$eval('#video-canvas', (c) => { const r = c.getBoundingClientRect(); return { w: r.width, h: r.height, cw: c.width, ch: c.height }; });
  await page.click('#video-canvas', { position: { x: ((x + 0.5) * box.w) / box.cw, y: ((y + 0.5) * box.h) / box.ch } });
}

/** Drops, clicks the bob at the truth's first position, tracks, exports; returns the parts. */
export async function trackSynthetic(page, o) {
  const types = { mp4: 'video/mp4', mov: 'video/quicktime', webm: 'video/webm', mkv: 'video/x-matroska' };
  await drop(page, o.name, o.buffer, types[o.container]);
  assert.equal(await videoState(page, ['opened', 'unreadable', 'failed']), 'opened', await text(page, '#video-error'));
  const truth = parse(o.truth);
  await clickFrame(page, truth[0].x_px, truth[0].y_px);
  if (o.scale) {
    // Two clicks at the ends of a segment of known length, and the length typed.
    await page.check('input[name=video-click][value=scale]');
    if (o.scale.drag) {
      // Dragged along the ruler, as a user would: press at one end, move, release at the other.
      await page.locator('#video-canvas').scrollIntoViewIfNeeded();
      const box = await page.locator('#video-canvas').boundingBox();
      const cw = await page.$eval('#video-canvas', (c) => c.width);
      const k = box.width / cw;
      const at = ([x, y]) => [box.x + (x + 0.5) * k, box.y + (y + 0.5) * k];
      await page.mouse.move(...at(o.scale.a));
      await page.mouse.down();
      await page.mouse.move(...at([(o.scale.a[0] + o.scale.b[0]) / 2, (o.scale.a[1] + o.scale.b[1]) / 2]), { steps: 4 });
      await page.mouse.move(...at(o.scale.b), { steps: 4 });
      await page.mouse.up();
    } else {
      await clickFrame(page, ...o.scale.a);
      await clickFrame(page, ...o.scale.b);
    }
    await page.fill('#video-scale-m', String(o.scale.m));
    await page.check('input[name=video-click][value=bob]');
  }
  const seq = Number(await attr(page, 'importSeq') ?? 0);
  const t0 = Date.now();
  await page.click('#video-track');
  assert.equal(await videoState(page, ['tracked', 'failed'], 120_000), 'tracked', await text(page, '#video-error'));
  const trackMs = Date.now() - t0;
  await page.waitForFunction((s) => Number(document.documentElement.dataset.importSeq ?? 0) > s, seq);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#video-export')]);
  const csv = await readFile(await download.path(), 'utf8');
  return { truth, track: parse(csv), csv, trackMs };
}

/** φ RMS error (°) over frames tracked, and the largest frame-time error (s). */
export function errors(track, truth, shift = 0) {
  assert.equal(track.length, truth.length, 'one tracked row per frame');
  let s = 0, n = 0, dt = 0;
  for (let i = 0; i < truth.length; i++) {
    dt = Math.max(dt, Math.abs(track[i].t_s - (truth[i].t_s + shift)));
    if (track[i].quality > 0 && truth[i].occluded === 0) { s += (track[i].phi_deg - truth[i].phi_deg) ** 2; n++; }
  }
  return { rms: Math.sqrt(s / n), n, dt };
}

