// Build input (scripts/build-web.sh bundles it with esbuild into www/pkg-video/demux.js, a classic
// script defining the global `Mediabunny`): the parts of mediabunny (MPL-2.0, vendored from
// node_modules at the version package.json pins) the video worker uses to read a video's
// container — MP4/MOV (ISO BMFF, QuickTime) and WebM/Matroska — and hand its encoded packets,
// with their presentation timestamps, to WebCodecs' VideoDecoder. Nothing else is bundled.
export { Input, BlobSource, MP4, QTFF, WEBM, MATROSKA, EncodedPacketSink } from 'mediabunny';
