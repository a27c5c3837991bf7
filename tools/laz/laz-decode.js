#!/usr/bin/env node
// laz-decode: turn the compressed points of a LAZ file into uncompressed LAS point records.
//
// One-shot use (by hand; runs on Node 18+):
//   node tools/laz/laz-decode.js FILE [FIRST_POINT [COUNT]]
//   node tools/laz/laz-decode.js FILE --pick STEP PICKS
//     only the records of points i * STEP for i < PICKS, in order (the LAS reader's colour-depth probe
//     reads these records of an uncompressed file); each chunk holding one is decoded up to its last.
//   stdout: exactly the point records an uncompressed .las of FILE would hold (record length bytes
//     each, in file order), for points FIRST_POINT .. FIRST_POINT+COUNT-1 (default: all).
//   stderr: on failure one line `laz-decode: FILE: chunk N (byte offset X): what was expected`
//     ("header" or "chunk table" instead of "chunk N" where no chunk is concerned).
//   exit: 0 after the last record (also when the reader closes stdout early: EPIPE),
//     2 for bad input (not LAZ, truncated, a chunk table that lies, a corrupt chunk), 1 otherwise.
//
// Server use (phongsplat's LAS reader keeps a few of these running, so Node and the WebAssembly
// decoder start once per process, not once per file):
//   node tools/laz/laz-decode.js --serve
//   stdin: one request per line, JSON: {"file": F, "first": A, "count": B} (a range, as above),
//     {"file": F, "pick": [STEP, PICKS]}, or {"file": F, "first": A, "count": B, "out": O, "at": P}:
//     the range's records written into the existing file O from byte P on (not to stdout).
//   stdout: per request a sequence of frames, each a header of two little-endian u32 (kind, length)
//     and `length` bytes: kind 0 records, kind 1 the end of a request that succeeded (length 0),
//     kind 2 the end of one that failed: the one-line message above, then a final byte, the exit code
//     the one-shot use would have (2 bad input, 1 otherwise). The server then waits for the next line.
//   exit: 0 at the end of stdin or when stdout is closed (EPIPE).
// Output is written synchronously in blocks of ~4 MiB, so a full pipe simply blocks this process
// (backpressure) and memory stays bounded.
//
// Only the file's first 64 KiB (its header and VLRs), the chunk table and one chunk at a time are read
// (fs.readSync at their offsets): never the whole of a file larger than that. Each chunk is decoded by
// laz-perf's ChunkDecoder from exactly its bytes plus zero padding; afterwards the decoder's read
// cursor must stand exactly at the chunk's end (LASzip's encoder ends every chunk so the decoder reads
// all of it and no more), which catches lying chunk tables and corrupt chunks the decoder itself does
// not complain about.
'use strict';
const fs = require('fs');

const BLOCK_BYTES = 4 << 20;  // output block size
const PAD = 65536;            // zero bytes after each chunk; reads into them mean a bad chunk
const CHECK_EVERY = 256;      // points between checks of the decoder's cursor (a power of two)
const BASE_SIZE = { 0: 20, 1: 28, 2: 26, 3: 34, 6: 30, 7: 36, 8: 38 };  // record size w/o extra bytes

class Bad extends Error {  // bad input: exit 2
  constructor(where, offset, msg) { super(msg); this.where = where; this.offset = offset; }
}

let file = '', fd = -1, fileSize = 0;  // the request being served (one at a time)
// The file's first HEAD_BYTES (all of a small file, as tiles of a few thousand points are), read once per
// request: the header, VLRs, chunk table and chunks inside it cost no further read.
const HEAD_BYTES = 1 << 16;
let head = Buffer.alloc(0);

function readAt(pos, len, where) {  // exactly len bytes at pos, or a Bad naming the truncation
  if (pos + len > fileSize) throw new Bad(where, pos, `file ends at byte ${fileSize}, ${len} bytes needed here`);
  if (pos + len <= head.length) return head.subarray(pos, pos + len);
  const b = Buffer.alloc(len);
  if (fs.readSync(fd, b, 0, len, pos) !== len) throw new Bad(where, pos, 'short read');
  return b;
}
const u64 = (b, o) => Number(b.readBigUInt64LE(o));  // exact below 2^53, far above any real file

// ---- LAS header, VLRs/EVLRs and the laszip VLR (user "laszip encoded", record 22204) ----
function readHeader() {
  const h = readAt(0, Math.min(fileSize, 375), 'header');
  if (h.toString('latin1', 0, 4) !== 'LASF') throw new Bad('header', 0, 'not a LAS/LAZ file (no LASF signature)');
  const minor = h[25];
  if (h.length < (minor >= 4 ? 375 : 227)) throw new Bad('header', 0, `file ends at byte ${fileSize}, inside the LAS 1.${minor} header`);
  const headerSize = h.readUInt16LE(94), pointOffset = h.readUInt32LE(96);
  const vlrCount = h.readUInt32LE(100), formatByte = h[104], recordLength = h.readUInt16LE(105);
  if ((formatByte & 0xc0) === 0) throw new Bad('header', 104, `point format byte ${formatByte} has no compression bit (6/7): not LAZ`);
  const format = formatByte & 0x3f;
  const is14 = minor >= 4;
  const total = is14 ? u64(h, 247) : h.readUInt32LE(107);
  if (!(format in BASE_SIZE)) throw new Bad('header', 104, `point format ${format} not supported (0-3, 6-8)`);
  if (recordLength < BASE_SIZE[format]) throw new Bad('header', 105, `record length ${recordLength} below ${BASE_SIZE[format]} for format ${format}`);
  let laz = null;
  const look = (pos, count, hdrLen, end) => {  // walk (E)VLR headers looking for the laszip VLR
    for (let i = 0; i < count && !laz; i++) {
      const v = readAt(pos, hdrLen, 'header');
      const len = hdrLen === 54 ? v.readUInt16LE(20) : u64(v, 20);
      if (v.toString('latin1', 2, 18).replace(/\0.*$/s, '') === 'laszip encoded' && v.readUInt16LE(18) === 22204) {
        if (pos + hdrLen + len > end) throw new Bad('header', pos, 'laszip VLR runs past its area');
        laz = parseLaszipVlr(readAt(pos + hdrLen, len, 'header'), pos + hdrLen);
      }
      pos += hdrLen + len;
    }
  };
  look(headerSize, vlrCount, 54, pointOffset);
  if (!laz && is14 && h.readUInt32LE(243) > 0) look(u64(h, 235), h.readUInt32LE(243), 60, fileSize);
  if (!laz) throw new Bad('header', headerSize, 'no laszip VLR ("laszip encoded", 22204)');
  if (laz.compressor !== (format <= 5 ? 2 : 3)) throw new Bad('header', laz.at, `laszip compressor ${laz.compressor} does not fit point format ${format} (2 for 0-5, 3 for 6-10)`);
  if (laz.itemBytes !== recordLength) throw new Bad('header', laz.at, `laszip items total ${laz.itemBytes} bytes, record length is ${recordLength}`);
  return { pointOffset, format, recordLength, total, chunkSize: laz.chunkSize };
}

// laszip VLR: u16 compressor (2 pointwise chunked, 3 layered chunked), u16 coder, u8 major, u8 minor,
// u16 revision, u32 options, u32 chunk size (0xFFFFFFFF: variable), i64 x2 (special EVLRs),
// u16 item count, then items of u16 type, u16 size, u16 version.
function parseLaszipVlr(d, at) {
  if (d.length < 34 || d.length < 34 + 6 * d.readUInt16LE(32)) throw new Bad('header', at, 'laszip VLR too short');
  let itemBytes = 0;
  for (let i = 0; i < d.readUInt16LE(32); i++) itemBytes += d.readUInt16LE(36 + 6 * i);
  return { at, compressor: d.readUInt16LE(0), chunkSize: d.readUInt32LE(12), itemBytes };
}

// ---- chunk table ----
// At the point data offset an i64 gives the table's position (-1: written by a streaming writer, the
// real position is then in the file's last 8 bytes). The table is u32 version (0), u32 chunk count,
// then per chunk, arithmetic coded with LASzip's integer compressor (32 bits, 2 contexts, each value
// predicted by the previous chunk's): the point count (variable chunk size only; context 0) and the
// chunk's byte size (context 1). Chunks follow each other from point data offset + 8.
function readChunkTable(hd) {
  const first = hd.pointOffset + 8;
  let at = Number(readAt(hd.pointOffset, 8, 'chunk table').readBigInt64LE(0));
  if (at === -1) at = Number(readAt(fileSize - 8, 8, 'chunk table').readBigInt64LE(0));
  if (at + 8 > fileSize) throw new Bad('chunk table', hd.pointOffset, `table offset ${at} lies beyond the end of the file (${fileSize} bytes): truncated file?`);
  if (at === hd.pointOffset) throw new Bad('chunk table', hd.pointOffset, 'no chunk table was written (compressor interrupted?)');
  if (at < first) throw new Bad('chunk table', hd.pointOffset, `table offset ${at} lies before the first chunk at ${first}`);
  const th = readAt(at, 8, 'chunk table'), n = th.readUInt32LE(4);
  if (th.readUInt32LE(0) !== 0) throw new Bad('chunk table', at, `version ${th.readUInt32LE(0)}, expected 0`);
  const variable = hd.chunkSize === 0xffffffff;
  if (!variable && hd.chunkSize === 0) throw new Bad('header', 0, 'laszip chunk size 0');
  const want = variable ? null : Math.ceil(hd.total / hd.chunkSize);
  if (want !== null && n !== want) throw new Bad('chunk table', at, `${n} chunks, ${hd.total} points in chunks of ${hd.chunkSize} need ${want}`);
  if (n > hd.total || n > (at - first) / hd.recordLength) throw new Bad('chunk table', at, `${n} chunks cannot fit ${hd.total} points in ${at - first} bytes`);
  const bytes = readAt(at + 8, Math.min(fileSize - at - 8, 64 + 20 * n), 'chunk table');
  const dec = new ArithDecoder(bytes), ic = new IntDecoder(dec);
  const counts = new Float64Array(n), starts = new Float64Array(n + 1);
  let sum = 0, prevCount = 0, prevSize = 0;
  starts[0] = first;
  for (let i = 0; i < n; i++) {
    counts[i] = variable ? (prevCount = ic.decode(prevCount, 0)) : Math.min(hd.chunkSize, hd.total - i * hd.chunkSize);
    prevSize = ic.decode(prevSize, 1);
    starts[i + 1] = starts[i] + prevSize;
    sum += counts[i];
    if (counts[i] === 0 || prevSize < hd.recordLength || starts[i + 1] > at)
      throw new Bad(`chunk ${i}`, starts[i], `table gives ${counts[i]} points, ${prevSize} bytes, ending at ${starts[i + 1]}; a chunk holds points and ends by the table at ${at}`);
  }
  if (dec.over) throw new Bad('chunk table', at + 8, 'table runs past the end of the file');
  if (sum !== hd.total) throw new Bad('chunk table', at, `chunk point counts sum to ${sum}, header says ${hd.total}`);
  if (n && starts[n] !== at) throw new Bad(`chunk ${n - 1}`, starts[n - 1], `chunks end at ${starts[n]}, table starts at ${at}`);
  return { counts, starts };
}

// LASzip's arithmetic decoder (Amir Said's coder), only what the chunk table needs, in uint32 maths.
class ArithDecoder {
  constructor(b) { this.b = b; this.pos = 0; this.over = false; this.length = 0xffffffff; this.value = 0; for (let i = 0; i < 4; i++) this.value = (this.value * 256 + this.byte()) >>> 0; }
  byte() { if (this.pos < this.b.length) return this.b[this.pos++]; this.over = true; return 0; }
  renorm() { do { this.value = ((this.value << 8) | this.byte()) >>> 0; this.length = (this.length << 8) >>> 0; } while (this.length < 0x1000000); }
  symbol(m) {  // adaptive multi-symbol model, decoded by bisection (same result as LASzip's table)
    const L = this.length >>> 15; let x = 0, y = this.length, sym = 0, n = m.n, k = n >> 1;
    do { const z = L * m.dist[k]; if (z > this.value) { n = k; y = z; } else { sym = k; x = z; } } while ((k = (sym + n) >> 1) !== sym);
    this.value -= x; this.length = y - x;
    if (this.length < 0x1000000) this.renorm();
    m.count[sym]++; if (--m.untilUpdate === 0) m.update();
    return sym;
  }
  bit(m) {  // adaptive bit model
    const x = m.p0 * (this.length >>> 13), sym = this.value >= x ? 1 : 0;
    if (sym) { this.value -= x; this.length -= x; } else { this.length = x; m.n0++; }
    if (this.length < 0x1000000) this.renorm();
    if (--m.untilUpdate === 0) m.update();
    return sym;
  }
  bits(k) {  // k raw bits
    if (k > 19) { const lo = this.bits(16); return (this.bits(k - 16) * 65536 + lo) >>> 0; }
    this.length = this.length >>> k; const s = Math.floor(this.value / this.length);
    this.value -= this.length * s;
    if (this.length < 0x1000000) this.renorm();
    return s;
  }
}
class SymbolModel {
  constructor(n) { this.n = n; this.dist = new Uint32Array(n); this.count = new Uint32Array(n).fill(1); this.total = 0; this.cycle = n; this.update(); this.untilUpdate = this.cycle = (n + 6) >> 1; }
  update() {
    if ((this.total += this.cycle) > 1 << 15) { this.total = 0; for (let i = 0; i < this.n; i++) this.total += (this.count[i] = (this.count[i] + 1) >>> 1); }
    const scale = Math.floor(0x80000000 / this.total); let sum = 0;
    for (let i = 0; i < this.n; i++) { this.dist[i] = (scale * sum) >>> 16; sum += this.count[i]; }
    this.cycle = Math.min((5 * this.cycle) >> 2, (this.n + 6) << 3); this.untilUpdate = this.cycle;
  }
}
class BitModel {
  constructor() { this.n0 = 1; this.n = 2; this.p0 = 1 << 12; this.cycle = this.untilUpdate = 4; }
  update() {
    if ((this.n += this.cycle) > 1 << 13) { this.n = (this.n + 1) >>> 1; this.n0 = (this.n0 + 1) >>> 1; if (this.n0 === this.n) this.n++; }
    this.p0 = (this.n0 * Math.floor(0x80000000 / this.n)) >>> 18;
    this.cycle = Math.min((5 * this.cycle) >> 2, 64); this.untilUpdate = this.cycle;
  }
}
class IntDecoder {  // LASzip IntegerCompressor(32 bits, 2 contexts, bits_high 8), decompress side
  // Each model is made when first used (LASzip makes them all up front): a model's state changes only
  // when it is used, so the values are the same, and a table of a few chunks no longer builds 34 models.
  constructor(dec) { this.dec = dec; this.k = [null, null]; this.c0 = new BitModel(); this.c = new Array(32).fill(null); }
  decode(pred, context) {
    const k = this.dec.symbol(this.k[context] || (this.k[context] = new SymbolModel(33))); let c;
    if (k === 0) c = this.dec.bit(this.c0);
    else if (k === 32) c = -0x80000000;
    else {
      c = this.dec.symbol(this.c[k - 1] || (this.c[k - 1] = new SymbolModel(k <= 8 ? 1 << k : 256)));
      if (k > 8) c = c * 2 ** (k - 8) + this.dec.bits(k - 8);
      c = c >= 2 ** (k - 1) ? c + 1 : c - (2 ** k - 1);
    }
    return (pred + c) >>> 0;  // wraps modulo 2^32 like the C++ int32 maths
  }
}

// ---- output: blocking writes; EAGAIN (non-blocking pipe or socket) waits, EPIPE ends quietly ----
const pause = new Int32Array(new SharedArrayBuffer(4));
function writeFd(outFd, buf, pos, len, at) {  // at: file position, or null for a stream
  while (len > 0) {
    let n;
    try { n = fs.writeSync(outFd, buf, pos, len, at); } catch (e) {
      if (e.code === 'EAGAIN') { Atomics.wait(pause, 0, 0, 2); continue; }
      if (e.code === 'EPIPE') process.exit(0);
      throw e;
    }
    pos += n; len -= n; if (at !== null) at += n;
  }
}
const frameHeader = Buffer.alloc(8);
function writeFrame(kind, buf, pos, len) {
  frameHeader.writeUInt32LE(kind, 0); frameHeader.writeUInt32LE(len, 4);
  writeFd(1, frameHeader, 0, 8, null);
  if (len > 0) writeFd(1, buf, pos, len, null);
}

// ---- one request: decode chunk by chunk ----
// req: { file, first, count } | { file, pick: [step, picks] } | { file, first, count, out, at };
// sink(heap, pos, len) takes the records in order.
let M = null;
async function decodeRequest(req, sink) {
  file = req.file;
  const pick = req.pick !== undefined;
  const step = pick ? req.pick[0] : 1, picks = pick ? req.pick[1] : 0;
  for (const a of pick ? [step, picks] : [req.first, req.count].filter((v) => v !== undefined))
    if (!Number.isSafeInteger(a) || a < 0) throw new Error('point numbers must be integers >= 0');
  if (typeof file !== 'string' || !file) throw new Error('no file named');
  if (pick && step === 0) throw new Error('--pick STEP must be at least 1');
  fd = fs.openSync(file, 'r');
  try {
    fileSize = fs.fstatSync(fd).size;
    head = Buffer.alloc(Math.min(fileSize, HEAD_BYTES));
    if (fs.readSync(fd, head, 0, head.length, 0) !== head.length) throw new Bad('header', 0, 'short read');
    const hd = readHeader(), { counts, starts } = readChunkTable(hd);
    // A pick: points p = i * step (i < picks); a range: every point of [firstPoint, firstPoint + count).
    if (pick && picks > 0 && (picks - 1) * step >= hd.total)
      throw new Error(`picks up to point ${(picks - 1) * step} beyond the ${hd.total} in the file`);
    const firstPoint = pick ? 0 : req.first !== undefined ? req.first : 0;
    const count = pick ? (picks === 0 ? 0 : (picks - 1) * step + 1) : req.count !== undefined ? req.count : hd.total - firstPoint;
    if (firstPoint + count > hd.total) throw new Error(`points ${firstPoint}+${count} beyond the ${hd.total} in the file`);
    const wanted = (p) => !pick || (p % step === 0 && p / step < picks);
    if (!M) {
      const { createLazPerf } = require('laz-perf');
      M = await createLazPerf({ print() {}, printErr() {} });  // keep wasm chatter off stdout/stderr
    }
    const rl = hd.recordLength, blockPoints = Math.max(1, Math.min(count, Math.floor(BLOCK_BYTES / rl)));
    let maxBytes = 0;
    for (let i = 0; i < counts.length; i++) maxBytes = Math.max(maxBytes, starts[i + 1] - starts[i]);
    const inPtr = M._malloc(maxBytes + PAD), outPtr = M._malloc(blockPoints * rl);
    try {
      if (!inPtr || !outPtr) throw new Error('out of memory');
      let base = 0, left = count;
      for (let ci = 0; ci < counts.length && left > 0; base += counts[ci], ci++) {
        if (base + counts[ci] <= firstPoint) continue;  // wholly before the range: not read at all
        let pickEnd = counts[ci];  // a pick decodes a chunk only up to its last picked point, skips it without one
        if (pick) {
          const last = Math.min(Math.floor((base + counts[ci] - 1) / step), picks - 1) * step;
          if (last < base) { left -= Math.min(left, counts[ci]); continue; }
          pickEnd = last - base + 1;
        }
        const size = starts[ci + 1] - starts[ci], where = `chunk ${ci}`;
        if (starts[ci] + size <= head.length) M.HEAPU8.set(head.subarray(starts[ci], starts[ci] + size), inPtr);
        else if (fs.readSync(fd, M.HEAPU8, inPtr, size, starts[ci]) !== size) throw new Bad(where, starts[ci], 'short read');
        M.HEAPU8.fill(0, inPtr + size, inPtr + size + PAD);
        const dec = new M.ChunkDecoder();
        try {
          dec.open(hd.format, rl, inPtr);
          // Address of the decoder's input cursor (laz-perf 0.0.7: ChunkDecoder -> chunk_decompressor ->
          // Private { shared_ptr decompressor; const char *buf }); checked to start at the chunk.
          const H = M.HEAPU32, curAt = H[H[dec.$$.ptr >> 2] >> 2] + 8;
          if (H[curAt >> 2] !== inPtr) throw new Error('laz-perf build not the expected 0.0.7 (cursor not found)');
          const cursor = () => M.HEAPU32[curAt >> 2] - inPtr;
          const skip = Math.max(0, firstPoint - base), end = Math.min(pickEnd, skip + left);
          let k = 0, i = 0;
          const past = () => new Bad(where, starts[ci] + size, `point ${i} of ${counts[ci]} needs bytes past the chunk's ${size}: corrupt chunk or lying chunk table`);
          try {
            for (; i < end; i++) {  // points before the range are decoded into slot 0 and dropped
              dec.getPoint(outPtr + k * rl);
              // The cursor is checked every CHECK_EVERY points (a point takes far fewer than PAD / CHECK_EVERY
              // bytes, so it cannot have run past the padding in between) and before records leave.
              if ((i & (CHECK_EVERY - 1)) === CHECK_EVERY - 1 && cursor() > size) throw past();
              if (i >= skip && (!pick || wanted(base + i)) && ++k === blockPoints) {
                if (cursor() > size) throw past();
                sink(M.HEAPU8, outPtr, k * rl); k = 0;
              }
            }
          } catch (e) {
            if (e instanceof Bad) throw e;
            throw new Bad(where, starts[ci] + cursor(), `decoder failed at point ${i} of ${counts[ci]} (${e.message || e})`);
          }
          if (cursor() > size) throw past();
          if (i === counts[ci] && cursor() !== size) throw new Bad(where, starts[ci] + cursor(), `${counts[ci]} points used ${cursor()} of the chunk's ${size} bytes: corrupt chunk or lying chunk table`);
          if (k > 0) sink(M.HEAPU8, outPtr, k * rl);
          left -= pick ? Math.min(left, counts[ci]) : end - skip;  // a pick's range starts at point 0
        } finally { dec.delete(); }
      }
      if (left !== 0) throw new Bad('chunk table', hd.pointOffset, `${left} requested points not in any chunk`);
    } finally {
      if (inPtr) M._free(inPtr);
      if (outPtr) M._free(outPtr);
    }
  } finally { fs.closeSync(fd); fd = -1; head = Buffer.alloc(0); }
}

function failure(e) {  // [message line, exit code]
  const bad = e instanceof Bad;
  const where = bad ? `${e.where} (byte offset ${e.offset})` : 'error';
  const msg = e && e.code === 'ENOENT' ? 'no such file' : (e && e.message) || String(e);
  return [`laz-decode: ${file}: ${where}: ${msg}`, bad ? 2 : 1];
}

// ---- server: requests from stdin, framed answers on stdout ----
let pending = Buffer.alloc(0);
function nextLine() {  // the next request line, or null at the end of stdin
  for (;;) {
    const nl = pending.indexOf(10);
    if (nl >= 0) { const line = pending.toString('utf8', 0, nl); pending = pending.subarray(nl + 1); return line; }
    const b = Buffer.alloc(65536);
    let n;
    try { n = fs.readSync(0, b, 0, b.length, null); } catch (e) {
      if (e.code === 'EAGAIN') { Atomics.wait(pause, 0, 0, 2); continue; }
      if (e.code === 'EOF') return null;
      throw e;
    }
    if (n === 0) return null;
    pending = Buffer.concat([pending, b.subarray(0, n)]);
  }
}

async function serve() {
  for (let line; (line = nextLine()) !== null;) {
    if (!line.trim()) continue;
    let outFd = -1;
    try {
      const req = JSON.parse(line);
      let sink = (heap, pos, len) => writeFrame(0, heap, pos, len);
      if (req.out !== undefined) {
        if (!Number.isSafeInteger(req.at) || req.at < 0) throw new Error('"at" must be a byte offset');
        outFd = fs.openSync(req.out, 'r+');
        let at = req.at;
        sink = (heap, pos, len) => { writeFd(outFd, heap, pos, len, at); at += len; };
      }
      await decodeRequest(req, sink);
      if (outFd >= 0) { fs.closeSync(outFd); outFd = -1; }
      writeFrame(1, null, 0, 0);
    } catch (e) {
      if (outFd >= 0) try { fs.closeSync(outFd); } catch (_) { /* already failed */ }
      const [msg, code] = failure(e);
      const body = Buffer.from(msg + '\0', 'utf8');
      body[body.length - 1] = code;
      writeFrame(2, body, 0, body.length);
    }
  }
}

// ---- one-shot: arguments, records on stdout ----
async function once() {
  const argv = process.argv, pick = argv[3] === '--pick';
  const args = argv.slice(pick ? 4 : 3).map(Number);
  file = argv[2];
  if (!file || argv.length > (pick ? 6 : 5) || (pick && args.length !== 2))
    throw new Error('usage: laz-decode.js FILE [FIRST_POINT [COUNT]] | FILE --pick STEP PICKS | --serve');
  const req = pick ? { file, pick: args } : { file, first: args[0], count: args[1] };
  await decodeRequest(req, (heap, pos, len) => writeFd(1, heap, pos, len, null));
}

(process.argv[2] === '--serve' ? serve() : once()).then(() => process.exit(0), (e) => {
  const [msg, code] = failure(e);
  try { fs.writeSync(2, msg + '\n'); } catch (_) { /* stderr gone */ }
  process.exit(code);
});
