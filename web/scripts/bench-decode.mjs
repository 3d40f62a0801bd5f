// node scripts/bench-decode.mjs STREAM [REPEATS] [TABLES...]: decode STREAM REPEATS times
// in one process with the bundled decoder and print JSON timings (ms per decode).
// Used by tools/bench_web_decoder.py.
import { readFileSync } from "node:fs";
import { decode, TableLibrary } from "../dist/mbmc.js";

const [stream, repeats = "20", ...tables] = process.argv.slice(2);
const data = new Uint8Array(readFileSync(stream));
const library = new TableLibrary();
for (const t of tables) library.addFile(new Uint8Array(readFileSync(t)), t);
const first = performance.now();
const out = decode(data, library);
const firstMs = performance.now() - first;
const times = [];
for (let i = 0; i < Number(repeats); i++) {
  const t = performance.now();
  decode(data, library);
  times.push(performance.now() - t);
}
times.sort((a, b) => a - b);
process.stdout.write(JSON.stringify({ frames: out.frames, dofs: out.dofs, first_ms: firstMs,
  median_ms: times[times.length >> 1], min_ms: times[0] }));
