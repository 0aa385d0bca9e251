// Test-only bundle (tests/e2e/video.test.mjs builds it with esbuild into out/e2e/mux.js, global
// `MB`): mediabunny's muxers, to wrap the WebCodecs-encoded synthetic videos in MP4 and WebM files.
export { Output, Mp4OutputFormat, WebMOutputFormat, BufferTarget, EncodedVideoPacketSource, EncodedPacket } from 'mediabunny';
