// The public API of the MBMC TypeScript decoder.
//
//   decode(bytes, tables?)  -> { frames, dofs, samples, header }   (whole stream)
//   new MbmcDecoder(tables?) .feed(chunk) / .finish()               (streaming)
//   { join: true } as the last argument of either: from a random access point (8.1.5)
//
// Samples are the exact integers of the decoding process (clause 8.7), frame
// major: sample of DOF d at frame f is samples[f * dofs + d].

import { BitstreamError } from "./errors.js";
import { concat, StreamDecoder, type UnitInfo } from "./decoder/stream_decoder.js";
import { TableLibrary } from "./decoder/table_library.js";
import type { SequenceInfo } from "./decoder/sequence.js";

export { BitstreamError, ERROR_CLASSES, type ErrorClass } from "./errors.js";
export { TableLibrary } from "./decoder/table_library.js";
export type { SequenceInfo, GroupInfo } from "./decoder/sequence.js";
export type { UnitInfo } from "./decoder/stream_decoder.js";
export { CHANNEL_TYPES } from "./decoder/sequence.js";
export { MODE_NAMES, PROFILES } from "./levels.js";

/** Table files (streams of table units, as `mbmc train` writes), or a ready library. */
export type Tables = TableLibrary | readonly Uint8Array[];

export interface Decoded {
  frames: number;
  dofs: number;
  samples: Int32Array;
  header: SequenceInfo;
  units: UnitInfo[];
}

function library(tables?: Tables): TableLibrary {
  if (tables === undefined) return new TableLibrary();
  if (tables instanceof TableLibrary) return tables;
  const lib = new TableLibrary();
  for (const file of tables) lib.addFile(file);
  return lib;
}

/** join: the stream starts at a random access point (the units before the first
 * segment_data unit, then those from the point on); output begins with the frame
 * after the point (8.1.5). */
export interface DecodeOptions {
  join?: boolean;
}

/** A streaming decoder: feed chunks of any size; each call returns the frames completed so far. */
export class MbmcDecoder {
  private readonly inner: StreamDecoder;

  constructor(tables?: Tables, path?: string, options: DecodeOptions = {}) {
    this.inner = new StreamDecoder(library(tables), path, options.join ?? false);
  }

  /** The sequence header, once its unit has been decoded. */
  get header(): SequenceInfo | null {
    return this.inner.seq;
  }

  get units(): UnitInfo[] {
    return this.inner.units;
  }

  /** Add a chunk of the stream; returns the samples of the frames it completes,
   * frame-major in DOF order (length a multiple of the number of DOFs, possibly 0). */
  feed(chunk: Uint8Array): Int32Array {
    return this.inner.feed(chunk);
  }

  /** The end of the stream: checks that it ended properly; returns any frames left (none). */
  finish(): Int32Array {
    return this.inner.finish();
  }
}

/** Decode a whole stream. Throws BitstreamError for a stream that violates the specification. */
export function decode(bytes: Uint8Array, tables?: Tables, options: DecodeOptions = {}): Decoded {
  const dec = new MbmcDecoder(tables, undefined, options);
  const samples = concat([dec.feed(bytes), dec.finish()]);
  const header = dec.header;
  if (header === null) throw new BitstreamError("truncated", "stream has no sequence header");
  const dofs = header.dofNames.length;
  return { frames: samples.length / dofs, dofs, samples, header, units: dec.units };
}
