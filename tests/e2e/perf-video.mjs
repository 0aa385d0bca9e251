// The page's video tracking speed, in headless Chromium (needs scripts/build-web.sh first):
//   node tests/e2e/perf-video.mjs [seconds=30] [height=1080] [fps=60]
// Renders the core's synthetic swing (16:9, `height` px, `fps`, `seconds` long), encodes it as
// H.264 High (avc1.640028, 12 Mbit/s) in the page and muxes it into an MP4, then drops it on a
// fresh page, clicks the bob and tracks it in the video worker, timing click → track on screen,
// while the main thread's animation frames are counted (the page must stay responsive). Prints
// the figures (copied into docs/benchmarks.md) and writes out/perf-video.json.
import { writeFile } from 'node:fs/promises';
import { cpus, loadavg } from 'node:os';
import { join } from 'node:path';
import { ROOT, startServer, launchBrowser, openApp } from './helpers.mjs';
import { buildMux, makeSynthetic, drop, parse, videoState, clickFrame, errors } from './video-helpers.mjs';

const [seconds = 30, height = 1080, fps = 60] = process.argv.slice(2).map(Number);
const width = Math.round((height * 16) / 9 / 2) * 2;
await buildMux();
const server = await startServer();
const browser = await launchBrowser();
const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s[Math.floor(s.length / 2)]; };
try {
  const maker = await openApp(browser, server.url);
  const o = { name: `swing-${height}p.mp4`, container: 'mp4', codec: 'avc', codecString: 'avc1.640028', bitrate: 12e6, width, height, fps, seconds, seed: 5 };
  const v = await makeSynthetic(maker.page, o);
  await maker.page.close();
  console.log(`made ${o.name}: ${(v.size / 1e6).toFixed(1)} MB, rendered and encoded in ${(v.encodeMs / 1000).toFixed(1)} s`);

  const { page } = await openApp(browser, server.url);
  await drop(page, o.name, v.buffer);
  if (await videoState(page, ['opened', 'unreadable', 'failed']) !== 'opened') throw new Error(await page.textContent('#video-error'));
  const truth = parse(v.truth);
  await clickFrame(page, truth[0].x_px, truth[0].y_px);
  await page.evaluate(() => {
    document.documentElement.dataset.video = 'clicked';
    const gaps = (globalThis.__gaps = []);
    let last = performance.now();
    // Counted from the click until the track is on screen.
    const tick = (t) => { gaps.push(t - last); last = t; if (document.documentElement.dataset.video !== 'tracked') requestAnimationFrame(tick); };
    requestAnimationFrame(tick);
  });
  const t0 = Date.now();
  await page.click('#video-track');
  if (await videoState(page, ['tracked', 'failed'], 600_000) !== 'tracked') throw new Error(await page.textContent('#video-error'));
  const ms = Date.now() - t0;
  const gaps = (await page.evaluate(() => globalThis.__gaps)).slice(1);
  const wasmMemoryBytes = Number(await page.evaluate(() => document.documentElement.dataset.videoWasmMemory));
  const summary = await page.textContent('#video-summary');
  console.log(`summary: ${summary}`);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#video-export')]);
  const { readFile } = await import('node:fs/promises');
  const e = errors(parse(await readFile(await download.path(), 'utf8')), truth);
  const sorted = [...gaps].sort((a, b) => a - b);
  const out = {
    date: new Date().toISOString(), chromium: browser.version(), cpus: cpus().length, loadavg: loadavg(),
    video: { width, height, fps, seconds, frames: truth.length, bytes: v.size },
    track_ms: ms, realtime_ratio: ms / 1000 / seconds, frames_per_s: truth.length / (ms / 1000),
    main_thread: { animation_frames: gaps.length, fps: gaps.length / (gaps.reduce((a, b) => a + b, 0) / 1000), median_gap_ms: median(gaps), p99_gap_ms: sorted[Math.floor(0.99 * (sorted.length - 1))], max_gap_ms: sorted[sorted.length - 1] },
    phi_rms_deg: e.rms, time_error_s: e.dt, worker_wasm_memory_bytes: wasmMemoryBytes, summary,
  };
  console.log(`tracked ${truth.length} frames (${width} × ${height}, ${fps} fps, ${seconds} s) in ${(ms / 1000).toFixed(1)} s: ${(out.frames_per_s).toFixed(0)} frames/s, ${(100 * out.realtime_ratio).toFixed(0)} % of the video's duration`);
  console.log(`main thread while tracking: ${out.main_thread.fps.toFixed(1)} animation frames/s, gap median ${out.main_thread.median_gap_ms.toFixed(1)} ms, 99th percentile ${out.main_thread.p99_gap_ms.toFixed(1)} ms, max ${out.main_thread.max_gap_ms.toFixed(1)} ms`);
  console.log(`φ ${e.rms.toFixed(4)}° RMS vs the truth; worst frame-time error ${e.dt.toExponential(1)} s`);
  console.log(`the video worker's wasm memory after the whole video: ${(wasmMemoryBytes / 2 ** 20).toFixed(1)} MiB (one ${width} × ${height} luma plane is ${(width * height / 2 ** 20).toFixed(1)} MiB; the video decoded would be ${(truth.length * width * height * 1.5 / 2 ** 30).toFixed(1)} GiB)`);
  await writeFile(join(ROOT, 'out', 'perf-video.json'), JSON.stringify(out, null, 2));
} finally {
  await browser.close();
  await server.close();
}
