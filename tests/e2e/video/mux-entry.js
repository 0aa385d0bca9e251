// Test-only bundle (tests/e2e/video-helpers.mjs builds it with esbuild into out/e2e/mux.js, global
// `MB`): mediabunny's muxers, to wrap the WebCodecs-encoded synthetic videos in MP4, MOV, WebM and
// Matroska files.
export { Output, Mp4OutputFormat, MovOutputFormat, WebMOutputFormat, MkvOutputFormat, BufferTarget, EncodedVideoPacketSource, EncodedPacket } from 'mediabunny';
