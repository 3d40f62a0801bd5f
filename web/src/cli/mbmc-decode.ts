// mbmc-decode INPUT OUTPUT [TABLES...]: decode a stream with the TypeScript
// decoder and write the raw form of clause 8.7 (little-endian int32, frame
// major). Table files may also be given as --tables FILE. Exit status 1 with
// one line `mbmc: error: ... [class] ...` for an invalid stream or bad input,
// 2 for bad usage.

import { readFileSync, renameSync, writeFileSync } from "node:fs";
import { BitstreamError, decode, TableLibrary } from "../index.js";

function usage(message: string): never {
  process.stderr.write(`usage: mbmc-decode INPUT OUTPUT [TABLES...]\nmbmc: error: ${message}\n`);
  process.exit(2);
}

function main(argv: string[]): number {
  const positional: string[] = [];
  const tables: string[] = [];
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === "--tables") {
      if (i + 1 >= argv.length) usage("--tables needs a file");
      tables.push(argv[++i]);
    } else if (argv[i] === "-h" || argv[i] === "--help") {
      process.stdout.write("usage: mbmc-decode INPUT OUTPUT [TABLES...]\n"
        + "Decode an MBMC stream; OUTPUT gets the raw samples (little-endian int32, frame-major).\n");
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
    const data = new Uint8Array(readFileSync(input));
    const decoded = decode(data, library);
    const raw = new Uint8Array(decoded.samples.length * 4);
    const view = new DataView(raw.buffer);
    decoded.samples.forEach((v, i) => view.setInt32(4 * i, v, true));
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
