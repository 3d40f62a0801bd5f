// mbmc-decode INPUT OUTPUT [TABLES...]: decode a stream with the TypeScript
// decoder and write the raw form of clause 8.7 (little-endian int32, frame
// major). Table files may also be given as --tables FILE; --chunk N feeds the
// stream to the streaming decoder N bytes at a time (the output must not
// depend on N, clause E.1); --join decodes a stream that starts at a random
// access point (8.1.5); --start frame:N outputs frames N onward, decoded from
// the random access point before N (seek.ts). Exit status 1 with
// one line `mbmc: error: ... [class] ...` for an invalid stream or bad input,
// 2 for bad usage.

import { readFileSync, renameSync, writeFileSync } from "node:fs";
import { BitstreamError, decode, MbmcDecoder, TableLibrary } from "../index.js";
import { joinedStream } from "../seek.js";

function usage(message: string): never {
  process.stderr.write(`usage: mbmc-decode INPUT OUTPUT [TABLES...]\nmbmc: error: ${message}\n`);
  process.exit(2);
}

function decodeInChunks(data: Uint8Array, library: TableLibrary, size: number, join: boolean): { samples: Int32Array; dofs: number } {
  const dec = new MbmcDecoder(library, undefined, { join });
  const chunks: Int32Array[] = [];
  for (let at = 0; at < data.length; at += size) chunks.push(dec.feed(data.subarray(at, at + size)));
  chunks.push(dec.finish());
  let n = 0;
  for (const c of chunks) n += c.length;
  const out = new Int32Array(n);
  n = 0;
  for (const c of chunks) { out.set(c, n); n += c.length; }
  return { samples: out, dofs: dec.header?.dofNames.length ?? 0 };
}

function main(argv: string[]): number {
  const positional: string[] = [];
  const tables: string[] = [];
  let chunk = 0;
  let join = false;
  let start = 0;
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === "--tables") {
      if (i + 1 >= argv.length) usage("--tables needs a file");
      tables.push(argv[++i]);
    } else if (argv[i] === "--chunk") {
      chunk = Number(argv[++i]);
      if (!Number.isInteger(chunk) || chunk < 1) usage("--chunk needs a whole number of bytes >= 1");
    } else if (argv[i] === "--join") {
      join = true;
    } else if (argv[i] === "--start") {
      const m = /^frame:(\d+)$/.exec(argv[++i] ?? "");
      if (m === null) usage("--start needs frame:N");
      start = Number(m[1]);
    } else if (argv[i] === "-h" || argv[i] === "--help") {
      process.stdout.write("usage: mbmc-decode [--chunk N] [--join] [--start frame:N] INPUT OUTPUT [TABLES...]\n"
        + "Decode an MBMC stream; OUTPUT gets the raw samples (little-endian int32, frame-major).\n"
        + "--join: the stream starts at a random access point; output begins after it.\n"
        + "--start frame:N: output frames N onward, decoded from the random access point before N.\n");
      return 0;
    } else {
      positional.push(argv[i]);
    }
  }
  if (positional.length < 2) usage("INPUT and OUTPUT are required");
  const [input, output, ...rest] = positional;
  tables.push(...rest);
  let current = input;
  try {
    const library = new TableLibrary();
    for (const path of tables) {
      current = path;
      library.addFile(new Uint8Array(readFileSync(path)), path);
    }
    current = input;
    let data: Uint8Array = new Uint8Array(readFileSync(input));
    let cut = 0;
    if (start > 0) {
      const joined = joinedStream(data, start);
      data = joined.bytes;
      join = joined.join;
      cut = start - joined.first;
    }
    const decoded = chunk ? decodeInChunks(data, library, chunk, join) : decode(data, library, { join });
    const samples = decoded.samples.subarray(cut * decoded.dofs);
    const raw = new Uint8Array(samples.length * 4);
    const view = new DataView(raw.buffer);
    samples.forEach((v, i) => view.setInt32(4 * i, v, true));
    // Written atomically, as the reference tools write their outputs.
    const tmp = `${output}.tmp-${process.pid}`;
    writeFileSync(tmp, raw);
    renameSync(tmp, output);
    return 0;
  } catch (exc) {
    if (exc instanceof BitstreamError) {
      const err = exc.place.path ? exc : exc.withPath(current);
      process.stderr.write(`mbmc: error: ${err.describe()}\n`);
      return 1;
    }
    const e = exc as NodeJS.ErrnoException;
    if (e && typeof e.code === "string" && e.syscall) {
      process.stderr.write(`mbmc: error: ${e.path ?? current}: ${e.code}\n`);
      return 1;
    }
    process.stderr.write(`mbmc: error: ${current}: internal error: ${String(exc)}\n`);
    return 3;
  }
}

process.exitCode = main(process.argv.slice(2));
