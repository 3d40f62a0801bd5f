// A stream decoded one random access interval at a time (informative), for the
// player's scrubber: the points come from the index unit (6.9) when the stream
// has one, else from its segment_data headers (../seek.ts), and a frame is
// decoded by starting at the last point before it (8.1.5), so seeking reads one
// interval of segment data, not the stream up to that frame. The player decodes
// the interval it shows first and the others in the background.

import { decode, MbmcDecoder, type UnitInfo } from "../index.js";
import type { TableLibrary } from "../decoder/table_library.js";
import type { SequenceInfo } from "../decoder/sequence.js";
import { accessPoints, units, type AccessPoint } from "../seek.js";
import { unitName, type Unit } from "../syntax/units.js";

const CHUNK = 4096;   // bytes fed to the decoder at a time while an interval is decoded

export type Reason = "first" | "seek" | "background";

export class IntervalDecoder {
  readonly header: SequenceInfo;
  readonly frames: number;
  readonly dofs: number;
  readonly samples: Int32Array;
  readonly units: UnitInfo[];
  readonly points: AccessPoint[];
  readonly log: [number, Reason][] = [];   // the intervals in the order they were decoded, and why
  private readonly decoded: boolean[];

  constructor(private readonly data: Uint8Array, private readonly tables: TableLibrary) {
    const found = units(data);
    this.units = unitInfo(found, data.length);
    this.points = accessPoints(data, found);
    const head = new MbmcDecoder(tables);
    head.feed(data.subarray(0, this.points.length ? this.points[0].offset : data.length));
    if (head.header === null) throw new Error("the stream has no sequence header before its segment data");
    this.header = head.header;
    this.dofs = this.header.dofNames.length;
    if (this.header.numFrames === null || this.points.length === 0) {
      // a live stream does not say how long it is: decode it whole, as one interval
      const whole = decode(data, tables).samples;
      this.frames = whole.length / this.dofs;
      this.points = [{ frame: 0, offset: 0 }];
      this.samples = whole;
      this.decoded = [true];
      this.log.push([0, "first"]);
    } else {
      this.frames = this.header.numFrames;
      this.samples = new Int32Array(this.frames * this.dofs);
      this.decoded = this.points.map(() => false);
    }
  }

  /** The interval that outputs `frame`: the last point before it (frame 0: the first). */
  intervalOf(frame: number): number {
    let i = 0;
    while (i + 1 < this.points.length && this.points[i + 1].frame < frame) i++;
    return i;
  }

  /** Frames first .. last (inclusive) that interval i outputs. */
  range(i: number): [number, number] {
    const first = i === 0 ? 0 : this.points[i].frame + 1;
    const last = i + 1 < this.points.length ? this.points[i + 1].frame : this.frames - 1;
    return [first, last];
  }

  isDecoded(i: number): boolean {
    return this.decoded[i];
  }

  get decodedCount(): number {
    return this.decoded.filter(Boolean).length;
  }

  /** Decode the interval holding `frame` if it is not yet; its index, or null when it was. */
  ensure(frame: number, reason: Reason): number | null {
    const i = this.intervalOf(frame);
    if (this.decoded[i]) return null;
    this.decodeInterval(i, reason);
    return i;
  }

  /** Decode the next interval not yet decoded, looking ahead of `frame` first (where playback
   * goes), then from the start; its index, or null when every one is. */
  decodeNext(frame = 0): number | null {
    const here = this.intervalOf(frame);
    let i = this.decoded.indexOf(false, here);
    if (i < 0) i = this.decoded.indexOf(false);
    if (i < 0) return null;
    this.decodeInterval(i, "background");
    return i;
  }

  private decodeInterval(i: number, reason: Reason): void {
    const [first, last] = this.range(i);
    const want = (last - first + 1) * this.dofs;
    const dec = new MbmcDecoder(this.tables, undefined, { join: i > 0 });
    const parts: Int32Array[] = [];
    let got = 0;
    const take = (samples: Int32Array) => { parts.push(samples); got += samples.length; };
    if (i > 0) take(dec.feed(this.data.subarray(0, this.points[0].offset)));
    for (let at = i === 0 ? 0 : this.points[i].offset; got < want && at < this.data.length; at += CHUNK) {
      take(dec.feed(this.data.subarray(at, Math.min(this.data.length, at + CHUNK))));
    }
    if (got < want) take(dec.finish());
    if (got < want) throw new Error(`the interval from frame ${first} ends after ${got / this.dofs} of its ${want / this.dofs} frames`);
    let offset = first * this.dofs;
    for (const p of parts) {
      const n = Math.min(p.length, first * this.dofs + want - offset);
      this.samples.set(p.subarray(0, n), offset);
      offset += n;
    }
    this.decoded[i] = true;
    this.log.push([i, reason]);
  }
}

/** The units of the stream with their sizes, from their headers alone (for the facts beside the player). */
function unitInfo(found: Unit[], end: number): UnitInfo[] {
  return found.map((u, k) => ({ type: u.unitType, name: unitName(u.unitType), offset: u.offset,
    size: (k + 1 < found.length ? found[k + 1].offset : end) - u.offset }));
}
