// End-to-end tests of the video panel (issue 15), in headless Chromium:
// a synthetic swing rendered by the core (bindings-video's SyntheticVideo, the same renderer as
// `pendulum render-frames`), encoded in the page with WebCodecs' VideoEncoder (H.264 High
// `avc1.640028`, VP9) and muxed with mediabunny into MP4 and WebM, is dropped on the page,
// the bob clicked, tracked, exported and diagnosed; φ(t) is checked against the renderer's
// truth. Also: a file named .mp4 that is not a video, and a stream the browser cannot decode.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { writeFile } from 'node:fs/promises';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { ROOT, SCREENSHOTS, openApp, assertClean, text, attr, sharedApp, diagnosisOutcome } from './helpers.mjs';
import { buildMux, makeSynthetic, drop, parse, videoState, clickFrame, trackSynthetic, errors } from './video-helpers.mjs';

const env = sharedApp();


/** The test videos, made once (in a served page) and dropped by each test as a user would. */
const VIDEOS = {
  // WebM stores times in whole milliseconds (its default timecode scale): exact to 0.5 ms.
  mp4: { name: 'swing-720p.mp4', container: 'mp4', codec: 'avc', codecString: 'avc1.640028', timeTol: 1e-6 },
  webm: { name: 'swing-720p.webm', container: 'webm', codec: 'vp9', codecString: 'vp09.00.31.08', timeTol: 0.5e-3 + 1e-9 },
};
// Made on first use (node:test's top-level `before` hooks do not wait for sharedApp's).
let making = null;
const videos = () => (making ??= makeAll());
async function makeAll() {
  const made = {};
  await buildMux();
  const { page } = await openApp(env.browser, env.server.url);
  for (const [k, c] of Object.entries(VIDEOS)) {
    made[k] = await makeSynthetic(page, { ...c, width: 1280, height: 720, fps: 60, seconds: 6, seed: 11 });
    console.log(`# ${c.name}: ${made[k].size} bytes, rendered and encoded in ${made[k].encodeMs.toFixed(0)} ms`);
  }
  await page.close();
  return made;
}



for (const [key, c] of Object.entries(VIDEOS)) {
  test(`a ${c.container.toUpperCase()} (${c.codecString}) video: click, track, export; φ within 0.1° RMS, frame times exact, then diagnosed`, async () => {
    await videos();
    const { page, log } = await openApp(env.browser, env.server.url);
    try {
      // A scale: 400 px said to be 0.5 m, dragged along in the MP4, its ends clicked in the WebM.
      const scale = { a: [100, 650], b: [500, 650], m: 0.5, drag: key === 'mp4' };
      const { truth, track, trackMs } = await trackSynthetic(page, { ...c, ...(await videos())[key], scale });
      const e = errors(track, truth);
      console.log(`# ${c.name}: tracked in ${trackMs} ms; φ ${e.rms.toFixed(4)}° RMS over ${e.n} frames; worst time error ${e.dt.toExponential(2)} s`);
      assert.ok(e.rms < 0.1, `φ within 0.1° RMS of the truth: ${e.rms}`);
      assert.ok(e.dt <= c.timeTol, `frame times from the container, to its resolution: ${e.dt} s`);
      const summary = await text(page, '#video-summary');
      assert.match(summary, /^Tracked 360 frames in [\d.]+ s: 0 lost, \d+ doubtful .*pivot \([\d.]+, [\d.]+\) px fitted/, summary);
      assert.match(summary, /360 frames at 60\.00\d fps .* a constant frame rate; no frame dropped or doubled/, summary);
      assert.doesNotMatch(summary, /Camera shake/, 'a still camera: no shake undone (compression noise is not shake)');
      assert.match(await text(page, '#import-summary'), /\(tracked\)/);
      // The length from the scale: the renderer's 417.6 px pendulum at 1.25 mm/px is 0.522 m.
      const said = await text(page, '#video-length-text');
      const lengthM = Number(/^Pivot to the tracked point: ([\d.]+) m/.exec(said)?.[1]);
      assert.ok(Math.abs(lengthM - (0.58 * 720 * 0.5) / 400) < 0.003, said);
      await page.click('#video-use-length');
      assert.equal(await page.inputValue('[name=L]'), lengthM.toPrecision(4));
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

test('the single file dist/pendulum.html tracks a video from file:// (worker and wasm embedded)', async () => {
  const { page, log } = await openApp(env.browser, pathToFileURL(join(ROOT, 'dist', 'pendulum.html')).href);
  try {
    const { truth, track } = await trackSynthetic(page, { ...VIDEOS.mp4, ...(await videos()).mp4 });
    const e = errors(track, truth);
    assert.ok(e.rms < 0.1 && e.dt < 1e-6, `φ ${e.rms}° RMS, times ${e.dt} s`);
    assert.match(await text(page, '#import-summary'), /^swing-720p\.mp4 \(tracked\): 360 rows/);
    assertClean(log, 'file:');
  } finally {
    await page.close();
  }
});

test('tracking can be cancelled: nothing is imported, and a second run works', async () => {
  const v = { ...VIDEOS.mp4, ...(await videos()).mp4 };
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await drop(page, v.name, v.buffer);
    assert.equal(await videoState(page, ['opened', 'unreadable', 'failed']), 'opened');
    const truth = parse(v.truth);
    await clickFrame(page, truth[0].x_px, truth[0].y_px);
    await page.locator('#video').screenshot({ path: join(SCREENSHOTS, 'video-opened-clicked.png') });
    const seq = await attr(page, 'importSeq');
    await page.click('#video-track');
    await page.click('#video-cancel');
    assert.equal(await videoState(page, ['cancelled', 'tracked']), 'cancelled');
    assert.match(await text(page, '#video-eta'), /^Cancelled after \d+ frames; nothing was imported\.$/);
    assert.equal(await attr(page, 'importSeq'), seq, 'no record imported');
    assert.equal(await page.isDisabled('#video-track'), false);
    await page.click('#video-track');
    assert.equal(await videoState(page, ['tracked', 'failed'], 120_000), 'tracked');
    assertClean(log, env.origin);
  } finally {
    await page.close();
  }
});

test('a stream this browser cannot decode (HEVC in Chromium on Linux) gets a message saying what to do', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    await buildMux();
    await page.addScriptTag({ url: '/out/e2e/mux.js' });
    // An MP4 whose one video track says HEVC (a minimal hvcC; the packets are never decoded).
    const b64 = await page.evaluate(async () => {
      const output = new MB.Output({ format: new MB.Mp4OutputFormat(), target: new MB.BufferTarget() });
      const source = new MB.EncodedVideoPacketSource('hevc');
      output.addVideoTrack(source, { frameRate: 30 });
      await output.start();
      const hvcc = new Uint8Array(23);
      hvcc[0] = 1; // configurationVersion; no parameter-set arrays
      const meta = { decoderConfig: { codec: 'hvc1.1.6.L93.B0', codedWidth: 640, codedHeight: 360, description: hvcc } };
      for (let i = 0; i < 3; i++) await source.add(new MB.EncodedPacket(new Uint8Array([0, 0, 0, 2, 0x26, 0x01]), i ? 'delta' : 'key', i / 30, 1 / 30), meta);
      await output.finalize();
      const bytes = new Uint8Array(output.target.buffer);
      return btoa(String.fromCharCode(...bytes));
    });
    await drop(page, 'phone-hevc.mp4', Buffer.from(b64, 'base64'));
    assert.equal(await videoState(page, ['opened', 'unreadable', 'failed']), 'unreadable');
    const msg = await text(page, '#video-error');
    await page.locator('.compare.panel').screenshot({ path: join(SCREENSHOTS, 'video-undecodable.png') });
    assert.match(msg, /^Could not open phone-hevc\.mp4: this browser cannot decode phone-hevc\.mp4's video stream \(hvc1[.\w]*, HEVC\/H\.265\)\. Re-export it as H\.264/, msg);
    assertClean(log, env.origin);
  } finally {
    await page.close();
  }
});

test('more containers and codecs: MOV/H.264, WebM/VP8, WebM/AV1, Matroska/VP9 track alike', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    for (const c of [
      // Shaken like a phone held in the hand (1.5 px RMS at 360p): followed and undone.
      { name: 'swing.mov', container: 'mov', codec: 'avc', codecString: 'avc1.640028', tol: 1e-6, shake: 1.5 },
      { name: 'swing-vp8.webm', container: 'webm', codec: 'vp8', codecString: 'vp8', tol: 0.5e-3 + 1e-9 },
      { name: 'swing-av1.webm', container: 'webm', codec: 'av1', codecString: 'av01.0.04M.08', tol: 0.5e-3 + 1e-9 },
      { name: 'swing.mkv', container: 'mkv', codec: 'vp9', codecString: 'vp09.00.31.08', tol: 0.5e-3 + 1e-9 },
    ]) {
      const o = { ...c, width: 640, height: 360, fps: 30, seconds: 2, seed: 4, bitrate: 2e6 };
      const v = await makeSynthetic(page, o);
      const { truth, track } = await trackSynthetic(page, { ...o, ...v });
      const e = errors(track, truth);
      console.log(`# ${c.name}: φ ${e.rms.toFixed(4)}° RMS, worst time error ${e.dt.toExponential(1)} s`);
      // Shaken at 360p, whole-pixel stabilisation with 0.75 px hysteresis leaves up to 0.75 px on
      // a 209 px pendulum (0.2°): 0.15° RMS allowed there; 0.1° for the still camera.
      assert.ok(e.rms < (c.shake ? 0.15 : 0.1), `${c.name}: φ ${e.rms}° RMS`);
      assert.ok(e.dt <= c.tol, `${c.name}: times ${e.dt} s`);
      assert.match(await text(page, '#video-info'), new RegExp(`^${c.name.replace('.', '\\.')}: `));
      if (c.shake) assert.match(await text(page, '#video-summary'), /Camera shake undone in \d+ frames \(up to [\d.]+ px\)\./);
    }
    assertClean(log, env.origin);
  } finally {
    await page.close();
  }
});

test('a hand in frame before the release: its frames are marked lost or doubtful, never confident, and the release is found', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    // The bob hangs held at its release angle from t = −1.2 s; a hand passes over it from −0.9 s
    // to −0.5 s; it is let go at 0. Container times are shifted by +1.2 s (no negative times).
    const o = { name: 'hand-before-release.mp4', container: 'mp4', codec: 'avc', codecString: 'avc1.640028', width: 1280, height: 720, fps: 60,
      seconds: 4, seed: 6, tFirst: -1.2, handStart: -0.9, handEnd: -0.5, timeShift: 1.2 };
    const v = await makeSynthetic(page, o);
    const { truth, track, csv } = await trackSynthetic(page, { ...o, ...v });
    await writeFile(join(ROOT, 'out', 'e2e', 'hand-before-release-track.csv'), csv); // for a look: pendulum diagnose …
    const covered = truth.map((r, i) => [r, track[i]]).filter(([r]) => r.occluded > 0.5);
    assert.ok(covered.length >= 3, 'the hand covers the bob in some frames');
    assert.ok(covered.every(([, t]) => t.quality < 0.5), 'where the hand covers the bob the track is lost or doubtful, not confident');
    const e = errors(track.filter((t) => t.quality >= 0.5), truth.filter((_, i) => track[i].quality >= 0.5), 1.2);
    assert.ok(e.rms < 0.1, `φ ${e.rms}° RMS where the track is good`);
    assert.match(await text(page, '#video-summary'), /Tracked 240 frames in [\d.]+ s: \d+ lost, \d+ doubtful/);
    await page.click('#diagnose-run');
    assert.equal(await diagnosisOutcome(page, 120_000), 'done', await text(page, '#status'));
    // The importer skips the track's doubtful rows (quality column below 0.5) as it skips the lost
    // ones, so the hold is a hold and the release is found where the hand let go (1.2 s on the
    // container's clock; the turning point at the release, within two frames of it).
    assert.match(await text(page, '#import-summary'), /rows skipped \((\d+ (NaN|doubtful track point)(, )?)+\)/);
    const release = await text(page, '#diagnose-release');
    const at = Number(/released at t = ([\d.]+) s/.exec(release)?.[1]);
    assert.ok(Math.abs(at - 1.2) <= 2.5 / 60, `release at ${at} s, let go at 1.2 s: ${release}`);
    assert.match(release, /held at/);
    await page.locator('#video').screenshot({ path: join(SCREENSHOTS, 'video-hand-before-release.png') });
    assertClean(log, env.origin);
  } finally {
    await page.close();
  }
});

test('dropped frames are read from the container times and reported, not papered over', async () => {
  const { page, log } = await openApp(env.browser, env.server.url);
  try {
    const o = { name: 'dropped.mp4', container: 'mp4', codec: 'avc', codecString: 'avc1.640028', width: 640, height: 360, fps: 30, seconds: 3, seed: 3, skip: [20, 41, 42] };
    const v = await makeSynthetic(page, o);
    const { truth, track } = await trackSynthetic(page, { ...o, ...v });
    const kept = truth.filter((_, i) => !o.skip.includes(i));
    assert.equal(track.length, kept.length);
    assert.ok(track.every((r, i) => Math.abs(r.t_s - kept[i].t_s) < 1e-6), 'each frame at its own time: no index × 1/fps');
    const summary = await text(page, '#video-summary');
    assert.match(summary, /87 frames at 30\.000 fps .*; 3 frame\(s\) dropped \(gaps of 1\.5 frames or more\)/, summary);
    assertClean(log, env.origin);
  } finally {
    await page.close();
  }
});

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
