// The video worker (issue 15): reads a video's container (mediabunny's demuxers, www/pkg-video/
// demux.js), decodes it with WebCodecs' VideoDecoder, and feeds each frame's luma plane and its
// presentation time to the Rust tracker (www/pkg-video/pendulum_video.js, bindings-video/).
// A classic worker: the single file (dist/pendulum.html) starts it from a blob: URL, which
// Chromium allows on file:// only for classic workers; there the three parts come concatenated.
//
// Protocol (page -> worker): {type: 'init', wasm} (a URL, or the wasm's bytes in the single
// file) -> {type: 'ready'} | {type: 'error', stage: 'init'}; {type: 'open', file} -> {type:
// 'opened', meta, bitmap}; {type: 'track', bob: [x, y], pivot: [x, y] | null} -> {type:
// 'progress', done, total, point: [x, y, q], t_s, bitmap?, circle?: [x, y, r]}* then {type: 'tracked', track, frames,
// wasmMemoryBytes} or
// {type: 'cancelled'}; {type: 'cancel'}; {type: 'frame', t_s} -> {type: 'frame', t_s, bitmap}.
// Errors: {type: 'error', stage, message}. Frames are streamed: at most a few are held at once.
/* global Mediabunny, wasm_bindgen */
'use strict';

if (typeof Mediabunny === 'undefined') importScripts('pkg-video/demux.js', 'pkg-video/pendulum_video.js');

let input = null; // the open video: { input, track, sink, meta }
let cancelled = false;
let wasmExports = null; // the video module's exports (its memory: reported with the track)

const fail = (stage, e) => self.postMessage({ type: 'error', stage, message: String(e?.message ?? e) });

/** Formats whose first plane is 8-bit luma (the tracker's input). */
const LUMA_FIRST = new Set(['I420', 'I420A', 'I422', 'I422A', 'I444', 'I444A', 'NV12']);
/** Formats of 8-bit RGB(A) pixels, turned into luma here. */
const RGB = new Set(['RGBA', 'RGBX', 'BGRA', 'BGRX']);

/** The frame's luma plane (visible rectangle): { plane, stride, width, height }. */
async function luma(frame) {
  const { width, height } = frame.visibleRect;
  const buf = new Uint8Array(frame.allocationSize());
  const layout = await frame.copyTo(buf);
  if (LUMA_FIRST.has(frame.format)) {
    const { offset, stride } = layout[0];
    return { plane: buf.subarray(offset, offset + stride * (height - 1) + width), stride, width, height };
  }
  if (RGB.has(frame.format)) {
    const { offset, stride } = layout[0];
    const bgr = frame.format.startsWith('B');
    const out = new Uint8Array(width * height);
    for (let y = 0; y < height; y++) {
      for (let x = 0, i = offset + y * stride; x < width; x++, i += 4) {
        const r = buf[bgr ? i + 2 : i], g = buf[i + 1], b = buf[bgr ? i : i + 2];
        out[y * width + x] = 0.299 * r + 0.587 * g + 0.114 * b + 0.5;
      }
    }
    return { plane: out, stride: width, width, height };
  }
  throw new Error(`the decoder gives frames in pixel format ${frame.format ?? 'unknown'} (e.g. 10-bit HDR), which the tracker does not read yet; re-export the video as 8-bit H.264`);
}

/** The frame as the page shows it (the container's rotation applied), as an ImageBitmap. */
function bitmap(frame, rotation) {
  const { width: w, height: h } = frame.visibleRect;
  const turned = rotation === 90 || rotation === 270;
  const c = new OffscreenCanvas(turned ? h : w, turned ? w : h);
  const g = c.getContext('2d');
  g.translate(c.width / 2, c.height / 2);
  g.rotate((rotation * Math.PI) / 180);
  g.drawImage(frame, -w / 2, -h / 2, w, h);
  return c.transferToImageBitmap();
}

/** Decodes packets from `start` (a key packet) in decode order, calling `onFrame(frame, t_s)` for
 * each decoded frame in presentation order (the frame is closed after it resolves), until
 * `onFrame` returns false or the packets end. t_s is the packet's presentation time from the
 * container, in seconds (exact: not the decoder's rounded microseconds). */
async function decode(start, onFrame) {
  const { track, sink, config } = input;
  const times = new Map(); // microsecond timestamp -> container seconds
  let chain = Promise.resolve(true);
  let held = 0;
  let stop = false;
  let decodeError = null;
  const decoder = new VideoDecoder({
    output: (frame) => {
      held++;
      chain = chain.then(async (go) => {
        try {
          if (go && !stop) {
            const t = times.get(frame.timestamp) ?? frame.timestamp / 1e6;
            if ((await onFrame(frame, t)) === false) stop = true;
          }
        } finally {
          frame.close();
          held--;
        }
        return !stop;
      });
    },
    error: (e) => { decodeError = e; },
  });
  decoder.configure(config);
  try {
    for await (const packet of sink.packets(start ?? undefined)) {
      if (stop || cancelled || decodeError) break;
      const chunk = packet.toEncodedVideoChunk();
      times.set(chunk.timestamp, packet.timestamp);
      decoder.decode(chunk);
      // Back-pressure: a few packets queued and a few frames held, never the whole video.
      while ((decoder.decodeQueueSize > 4 || held > 3) && !decodeError) await new Promise((r) => setTimeout(r, 0));
    }
    if (!decodeError && decoder.state === 'configured' && !stop && !cancelled) await decoder.flush();
    await chain;
  } finally {
    if (decoder.state !== 'closed') decoder.close();
  }
  if (decodeError) throw new Error(`the ${track.codec} decoder failed: ${decodeError.message ?? decodeError}`);
}

async function open(file) {
  input?.input.dispose();
  input = null;
  const { Input, BlobSource, MP4, QTFF, WEBM, MATROSKA, EncodedPacketSink } = Mediabunny;
  const inp = new Input({ formats: [MP4, QTFF, WEBM, MATROSKA], source: new BlobSource(file) });
  let format;
  try {
    format = await inp.getFormat();
  } catch {
    throw new Error(`${file.name} is not a video this page can read: no MP4, MOV, WebM or Matroska container in it`);
  }
  const track = await inp.getPrimaryVideoTrack();
  if (!track) throw new Error(`${file.name} (${format.name}) holds no video track`);
  const codec = track.codec;
  const config = await track.getDecoderConfig();
  const support = config ? await VideoDecoder.isConfigSupported(config).catch(() => ({ supported: false })) : { supported: false };
  if (!support.supported) {
    const what = config?.codec ?? codec ?? 'an unknown codec';
    throw Object.assign(new Error(`this browser cannot decode ${file.name}'s video stream (${what}${codec === 'hevc' ? ', HEVC/H.265' : ''}). Re-export it as H.264 (“most compatible” on a phone), or open the page in a browser that decodes it`), { kind: 'undecodable' });
  }
  const stats = await track.computePacketStats();
  const rotation = track.rotation ?? 0;
  const meta = {
    name: file.name,
    container: format.name,
    codec: config.codec,
    coded: [track.codedWidth, track.codedHeight],
    rotation,
    frames: stats.packetCount,
    fps: stats.averagePacketRate,
    duration_s: await track.computeDuration(),
  };
  input = { input: inp, track, sink: new EncodedPacketSink(track), config, rotation, meta };
  let first = null;
  await decode(null, async (frame, t) => {
    first = { bitmap: bitmap(frame, rotation), t };
    return false;
  });
  if (!first) throw new Error(`${file.name}: no frame could be decoded`);
  meta.width = first.bitmap.width;
  meta.height = first.bitmap.height;
  meta.t_first_s = first.t;
  self.postMessage({ type: 'opened', meta, bitmap: first.bitmap }, [first.bitmap]);
}

async function track(bob, pivot) {
  if (!input) throw new Error('open a video first');
  cancelled = false;
  const total = input.meta?.frames ?? 0;
  let tracker = null;
  let done = 0;
  let lastPost = 0;
  let lastPicture = 0;
  await decode(null, async (frame, t) => {
    const { plane, stride, width, height } = await luma(frame);
    let point;
    if (!tracker) {
      tracker = new wasm_bindgen.VideoTrack(plane, width, height, stride, input.rotation, t, bob[0], bob[1]);
      point = [bob[0], bob[1], 1];
    } else {
      point = tracker.push(plane, stride, t);
    }
    done++;
    const now = performance.now();
    if (now - lastPost > 100) {
      lastPost = now;
      const msg = { type: 'progress', done, total, point, t_s: t };
      if (now - lastPicture > 400) {
        lastPicture = now;
        const c = tracker.circle_so_far();
        if (c.length === 3) msg.circle = Array.from(c);
        msg.bitmap = bitmap(frame, input.rotation);
        self.postMessage(msg, [msg.bitmap]);
      } else self.postMessage(msg);
    }
    return !cancelled;
  });
  if (cancelled) {
    tracker?.free();
    self.postMessage({ type: 'cancelled', done });
    return;
  }
  if (!tracker) throw new Error('no frame could be decoded');
  const json = tracker.finish(pivot ? pivot[0] : undefined, pivot ? pivot[1] : undefined);
  tracker.free();
  // The wasm memory after the whole video: frames are streamed, so it stays at a few frames'
  // worth (the background model, two luma planes, small crops), whatever the video's length.
  self.postMessage({ type: 'tracked', track: JSON.parse(json), frames: done, wasmMemoryBytes: wasmExports?.memory?.buffer.byteLength ?? null });
}

/** The frame shown at time t_s (the scrubber): decoded from the key frame before it. */
async function frameAt(t) {
  if (!input) return;
  const key = await input.sink.getKeyPacket(t, { verifyKeyPackets: true });
  let best = null;
  await decode(key, async (frame, ft) => {
    if (ft <= t + 1e-9) {
      best?.bitmap.close();
      best = { bitmap: bitmap(frame, input.rotation), t: ft };
    }
    return ft < t + 1e-9;
  });
  if (best) self.postMessage({ type: 'frame', t_s: best.t, bitmap: best.bitmap }, [best.bitmap]);
}

let busy = Promise.resolve();
self.onmessage = (e) => {
  const m = e.data;
  if (m.type === 'cancel') { cancelled = true; return; }
  busy = busy.then(async () => {
    try {
      if (m.type === 'init') {
        wasmExports = await wasm_bindgen({ module_or_path: m.wasm });
        self.postMessage({ type: 'ready' });
      } else if (m.type === 'open') await open(m.file);
      else if (m.type === 'track') await track(m.bob, m.pivot);
      else if (m.type === 'frame') await frameAt(m.t_s);
    } catch (err) {
      fail(m.type, err);
    }
  });
};
