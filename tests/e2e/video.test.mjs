// End-to-end tests of the video panel (issue 15), in headless Chromium:
// a synthetic swing rendered by the core (bindings-video's SyntheticVideo, the same renderer as
// `pendulum render-frames`), encoded in the page with WebCodecs' VideoEncoder (H.264 High
// `avc1.640028`, VP9) and muxed with mediabunny into MP4 and WebM, is dropped on the page,
// the bob clicked, tracked, exported and diagnosed; φ(t) is checked against the renderer's
// truth. Also: a file named .mp4 that is not a video, and a stream the browser cannot decode.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdir, readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { ROOT, SCREENSHOTS, openApp, assertClean, text, attr, sharedApp, diagnosisOutcome } from './helpers.mjs';

const env = sharedApp();
const MUX = join(ROOT, 'out', 'e2e', 'mux.js');

before(async () => {
  await mkdir(join(ROOT, 'out', 'e2e'), { recursive: true });
  execFileSync(join(ROOT, 'node_modules', '.bin', 'esbuild'), [
    join(ROOT, 'tests', 'e2e', 'video', 'mux-entry.js'), '--bundle', '--minify', '--format=iife', '--global-name=MB',
    '--log-level=warning', `--outfile=${MUX}`,
  ]);
});

/** In the page: renders the synthetic swing, encodes and muxes it, and drops the file on the
 * page's file input. Returns { truth (CSV text), bytes, encodeMs }. */
async function dropSynthetic(page, o) {
  await page.addScriptTag({ url: '/out/e2e/mux.js' });
  await page.addScriptTag({ url: '/www/pkg-video/pendulum_video.js' });
  return page.evaluate(async (o) => {
    /* global wasm_bindgen, MB */
    await wasm_bindgen({ module_or_path: '/www/pkg-video/pendulum_video_bg.wasm' });
    const v = new wasm_bindgen.SyntheticVideo(o.width, o.height, o.fps, o.seconds, BigInt(o.seed), o.noise ?? 2, o.flicker ?? 0, o.tilt ?? 0, o.handStart ?? 0, o.handEnd ?? 0, o.tFirst ?? 0);
    const webm = o.container === 'webm';
    const output = new MB.Output({ format: webm ? new MB.WebMOutputFormat() : new MB.Mp4OutputFormat(), target: new MB.BufferTarget() });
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
    for (let i = 0; i < v.frames(); i++) {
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
    const file = new File([bytes], o.name, { type: webm ? 'video/webm' : 'video/mp4' });
    const dt = new DataTransfer();
    dt.items.add(file);
    const input = document.getElementById('file');
    input.files = dt.files;
    input.dispatchEvent(new Event('change'));
    return { truth: v.truth_csv(), size: bytes.length, encodeMs };
  }, o);
}

const parse = (csv) => {
  const [head, ...rows] = csv.trim().split('\n');
  const cols = head.split(',');
  return rows.map((r) => Object.fromEntries(r.split(',').map((v, i) => [cols[i], Number(v)])));
};

/** Waits for data-video to be one of `states`; returns it. */
async function videoState(page, states, timeout = 60_000) {
  await page.waitForFunction((s) => s.includes(document.documentElement.dataset.video), states, { timeout });
  return attr(page, 'video');
}

/** Clicks the canvas at frame pixel (x, y). */
async function clickFrame(page, x, y) {
  const box = await page.$eval('#video-canvas', (c) => { const r = c.getBoundingClientRect(); return { w: r.width, h: r.height, cw: c.width, ch: c.height }; });
  await page.click('#video-canvas', { position: { x: ((x + 0.5) * box.w) / box.cw, y: ((y + 0.5) * box.h) / box.ch } });
}

/** Drops, clicks the bob at the truth's first position, tracks, exports; returns the parts. */
async function trackSynthetic(page, o) {
  const made = await dropSynthetic(page, o);
  assert.equal(await videoState(page, ['opened', 'unreadable', 'failed']), 'opened', await text(page, '#video-error'));
  const truth = parse(made.truth);
  await clickFrame(page, truth[0].x_px, truth[0].y_px);
  const seq = Number(await attr(page, 'importSeq') ?? 0);
  const t0 = Date.now();
  await page.click('#video-track');
  assert.equal(await videoState(page, ['tracked', 'failed'], 120_000), 'tracked', await text(page, '#video-error'));
  const trackMs = Date.now() - t0;
  await page.waitForFunction((s) => Number(document.documentElement.dataset.importSeq ?? 0) > s, seq);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#video-export')]);
  const csv = await readFile(await download.path(), 'utf8');
  return { made, truth, track: parse(csv), csv, trackMs };
}

/** φ RMS error (°) over frames tracked, and the largest frame-time error (s). */
function errors(track, truth, shift = 0) {
  assert.equal(track.length, truth.length, 'one tracked row per frame');
  let s = 0, n = 0, dt = 0;
  for (let i = 0; i < truth.length; i++) {
    dt = Math.max(dt, Math.abs(track[i].t_s - (truth[i].t_s + shift)));
    if (track[i].quality > 0 && truth[i].occluded === 0) { s += (track[i].phi_deg - truth[i].phi_deg) ** 2; n++; }
  }
  return { rms: Math.sqrt(s / n), n, dt };
}

for (const c of [
  // WebM stores times in whole milliseconds (its default timecode scale): exact to 0.5 ms.
  { name: 'swing-720p.mp4', container: 'mp4', codec: 'avc', codecString: 'avc1.640028', timeTol: 1e-6 },
  { name: 'swing-720p.webm', container: 'webm', codec: 'vp9', codecString: 'vp09.00.31.08', timeTol: 0.5e-3 + 1e-9 },
]) {
  test(`a ${c.container.toUpperCase()} (${c.codecString}) video: click, track, export; φ within 0.1° RMS, frame times exact, then diagnosed`, async () => {
    const { page, log } = await openApp(env.browser, env.server.url);
    try {
      const o = { ...c, width: 1280, height: 720, fps: 60, seconds: 6, seed: 11 };
      const { made, truth, track, trackMs } = await trackSynthetic(page, o);
      const e = errors(track, truth);
      console.log(`# ${c.name}: ${made.size} bytes, encoded in ${made.encodeMs.toFixed(0)} ms, tracked in ${trackMs} ms; φ ${e.rms.toFixed(4)}° RMS over ${e.n} frames; worst time error ${e.dt.toExponential(2)} s`);
      assert.ok(e.rms < 0.1, `φ within 0.1° RMS of the truth: ${e.rms}`);
      assert.ok(e.dt <= c.timeTol, `frame times from the container, to its resolution: ${e.dt} s`);
      const summary = await text(page, '#video-summary');
      assert.match(summary, /^Tracked 360 frames in [\d.]+ s: 0 lost, \d+ doubtful .*pivot \([\d.]+, [\d.]+\) px fitted/, summary);
      assert.match(summary, /360 frames at 60\.00\d fps .* a constant frame rate; no frame dropped or doubled/, summary);
      assert.match(await text(page, '#import-summary'), /\(tracked\)/);
      assert.equal(await page.isHidden('#video-scrubber'), false, 'the scrubber after tracking');
      // Scrub to frame 100: the frame shown is the one at its time.
      await page.$eval('#video-scrub', (s) => { s.value = '100'; s.dispatchEvent(new Event('input')); });
      await page.waitForFunction((t) => Math.abs(Number(document.documentElement.dataset.videoShown) - t) < 1e-6, track[100].t_s);
      assert.match(await text(page, '#video-frame'), /^#100 t = 1\.66(67|70) s, φ = /);
      await page.screenshot({ path: join(SCREENSHOTS, `video-${c.container}-tracked.png`), fullPage: false });
      await page.click('#diagnose-run');
      assert.equal(await diagnosisOutcome(page, 120_000), 'done', await text(page, '#status'));
      assert.match(await text(page, '#diagnose-verdict'), /^Verdict: /);
      assertClean(log, env.origin);
    } finally {
      await page.close();
    }
  });
}

test('a file named .mp4 that is not a video gets a clear message and nothing is lost', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await page.setInputFiles('#file', { name: 'notes.mp4', mimeType: 'video/mp4', buffer: Buffer.from('t,phi\n0,1\n1,2\n') });
    assert.equal(await videoState(page, ['opened', 'unreadable', 'failed']), 'unreadable');
    assert.match(await text(page, '#video-error'), /^Could not open notes\.mp4: notes\.mp4 is not a video this page can read: no MP4, MOV, WebM or Matroska container in it\. Nothing else on the page changed\./);
    assert.match(await text(page, '#status'), /not a video/);
    log.errors = log.errors.filter((e) => !/Failed to load resource/.test(e));
    assertClean(log, env.origin);
  } finally {
    await page.close();
  }
});
