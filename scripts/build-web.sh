#!/usr/bin/env bash
# Release build of the web page: wasm (pendulum-web) -> wasm-bindgen --target web -> www/pkg/,
# npm binaryen's wasm-opt -Oz, sizes, then the single-file dist/pendulum.html (works from file://).
# Needs `bash scripts/setup.sh --web` first (serve.sh and test.sh run it).
set -euo pipefail
cd "$(dirname "$0")/.."
eval "$(bash scripts/setup.sh --web --print-env)"

TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
# Profile `wasm` (Cargo.toml): release with opt-level "z" and fat LTO, for size (gzipped < 300 KB).
WASM_IN="$TARGET_DIR/wasm32-unknown-unknown/wasm/pendulum_web.wasm"
OUT=www/pkg
BG="$OUT/pendulum_web_bg.wasm"

kib() { awk -v b="$1" 'BEGIN { printf "%.1f KiB", b / 1024 }'; }
sizes() { echo "$(kib "$(stat -c %s "$1")") raw, $(kib "$(gzip -9c "$1" | wc -c)") gzipped"; }

# PANIC_HOOK=1: a debugging build whose panics print their message in the browser console
# (console_error_panic_hook, 0.6 KB gzipped; off by default, the page's budget has no room for
# it). Without it a panic reaches the page as the worker's "unreachable" error.
FEATURES=()
[ "${PANIC_HOOK:-0}" = 1 ] && FEATURES=(--features console_error_panic_hook)
echo "[build-web] cargo build -p pendulum-web --target wasm32-unknown-unknown --profile wasm ${FEATURES[*]+${FEATURES[*]}}"
cargo build -p pendulum-web --target wasm32-unknown-unknown --profile wasm ${FEATURES[@]+"${FEATURES[@]}"}

echo "[build-web] wasm-bindgen --target web --out-dir $OUT"
rm -rf "$OUT"
wasm-bindgen --target web --out-dir "$OUT" "$WASM_IN"
before="$(sizes "$BG")"

echo "[build-web] wasm-opt -Oz, a --flatten --rereloop round, --converge, functions ordered by name (npm binaryen: $(wasm-opt --version))"
# --converge: repeat the passes while they shrink the module (0.5 KB gzipped).
# --flatten --rereloop between two -Oz rounds (1.9 KB gzipped, 2026-12-22; 30 s more to build):
# flatten the IR, rebuild its control flow from scratch (binaryen's Relooper), and let -Oz shrink
# what that exposes. The page's diagnosis is as fast (`node tests/e2e/perf-realdata.mjs 3`,
# docs/web.md).
# --reorder-functions-by-name, last (2.0-2.8 KB gzipped, 2026-12-25): the code section in the
# order of the functions' names, so that the monomorphised copies of one generic function, and a
# module's functions, sit next to each other, inside gzip's 32 KB window, where one copy
# compresses against the last. It changes no instruction, only the order. With it a second
# flatten/rereloop round (0.3 KB without it) gives nothing (298,675 against 297,946 bytes), so
# there is one.
# --low-memory-unused, --zero-filled-memory (1.6 KB gzipped): both hold for this module: rustc's
# wasm32 layout puts the stack first and the data at 1 MiB (nothing addresses the first 1024
# bytes), and the memory is the module's own (exported, not imported), so it starts zeroed.
# --strip-producers, --strip-target-features (0.2 KB gzipped): two custom sections for tools (who
# compiled it, which features it was built for); no browser reads them.
wasm-opt -Oz --flatten --rereloop -Oz -Oz --converge --reorder-functions-by-name --low-memory-unused --zero-filled-memory --strip-producers --strip-target-features --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
  --enable-mutable-globals --enable-reference-types --enable-multivalue \
  "$BG" -o "$BG.opt"
mv "$BG.opt" "$BG"
echo "[build-web] $BG: after wasm-bindgen $before; after wasm-opt -Oz $(sizes "$BG")"
gz="$(gzip -9c "$BG" | wc -c)"
if [ "$gz" -ge 300000 ] && [ "${PANIC_HOOK:-0}" = 1 ]; then
  echo "[build-web] note: the debugging build (PANIC_HOOK=1) is $gz bytes gzipped, over the page's budget of 300 KB"
elif [ "$gz" -ge 300000 ]; then
  echo "[build-web] error: the wasm is $gz bytes gzipped, over the page's budget of 300 KB (300000 bytes)" >&2
  exit 1
fi

# ---- the video module (issue 15), loaded by the page only when a video is dropped ----------------
# bindings-video -> wasm-bindgen --target no-modules (a classic script: the video worker is a
# classic worker, which file:// pages can start from a blob: URL) -> wasm-opt -O3 (speed: the
# tracker runs once per frame); mediabunny's demuxers bundled by esbuild into one classic script.
VOUT=www/pkg-video
VIN="$TARGET_DIR/wasm32-unknown-unknown/wasm-video/pendulum_video.wasm"
echo "[build-web] cargo build -p pendulum-video --target wasm32-unknown-unknown --profile wasm-video"
cargo build -p pendulum-video --target wasm32-unknown-unknown --profile wasm-video
rm -rf "$VOUT"
wasm-bindgen --target no-modules --no-typescript --out-dir "$VOUT" "$VIN"
wasm-opt -O3 --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
  --enable-mutable-globals --enable-reference-types --enable-multivalue \
  "$VOUT/pendulum_video_bg.wasm" -o "$VOUT/pendulum_video_bg.wasm.opt"
mv "$VOUT/pendulum_video_bg.wasm.opt" "$VOUT/pendulum_video_bg.wasm"
esbuild www/video/demux-entry.js --bundle --minify --format=iife --global-name=Mediabunny \
  --target=chrome110 --log-level=warning --outfile="$VOUT/demux.js"
echo "[build-web] video module: $VOUT/pendulum_video_bg.wasm $(sizes "$VOUT/pendulum_video_bg.wasm"); demuxer $VOUT/demux.js $(sizes "$VOUT/demux.js")"

node scripts/csp.mjs --check index.html
node scripts/make-single-html.mjs index.html dist/pendulum.html
echo "[build-web] served page: index.html (+ www/, www/pkg/); single file: dist/pendulum.html"
