// 8.1 The decoding process: units in stream order, in pieces of any size; each
// frame is output as soon as every group has reconstructed it (8.7).

import { BitstreamError, type ErrorClass } from "../errors.js";
import { MODE_GESTURE, MODE_HYBRID, MODE_TRANSFORM, type Level } from "../levels.js";
import { RangeDecoder } from "../entropy/range_decoder.js";
import { BitReader } from "../syntax/bits.js";
import { parseSegmentDataHeader } from "../syntax/segment_data_header.js";
import { parseLayout, parseSequenceHeader, type LayoutSyntax } from "../syntax/sequence_header.js";
import { parseTableRef } from "../syntax/table_ref.js";
import { parseIndex } from "../syntax/index_unit.js";
import { IndexCheck, type SegmentHeader } from "./index_check.js";
import { TableLibrary } from "./table_library.js";
import {
  crcBytes, unitName, UnitReader, UNIT_END_OF_STREAM, UNIT_GESTURE_TABLE, UNIT_INDEX, UNIT_LAYOUT, UNIT_POSTURE_TABLE,
  UNIT_SEGMENT_DATA, UNIT_SEQUENCE_HEADER, UNIT_TABLE_REF, type Unit,
} from "../syntax/units.js";
import { GroupReconstruction } from "./reconstruct.js";
import { decodeSegmentPayload } from "./segments.js";
import { sequenceInfo, type SequenceInfo } from "./sequence.js";
import { groupDictionary, parseDictionary, parseTable, type GestureTable, type PostureTable } from "./tables.js";

/** What a unit was, for players and tools (not part of the decoding process). */
export interface UnitInfo {
  type: number;
  name: string;
  offset: number;
  size: number;          // whole unit: type, size code, payload, CRC
  group?: number;        // segment_data, table units
  segments?: number;     // segment_data
}

export class StreamDecoder {
  seq: SequenceInfo | null = null;
  readonly units: UnitInfo[] = [];
  private readonly reader: UnitReader;
  private groups: GroupReconstruction[] = [];
  private readonly postureTables = new Map<number, PostureTable>();
  private readonly gestureTables = new Map<number, GestureTable>();
  private framesOut = 0;
  private ended = false;
  private index: IndexCheck | null = null;
  private lastSegment: SegmentHeader | null = null;

  /** With `join`, the decoder starts at a random access point: each group's units may
   * begin with one marked random_access at any frame (8.1.5). */
  constructor(private readonly library: TableLibrary = new TableLibrary(), private readonly path?: string,
              private readonly join = false) {
    this.reader = new UnitReader(path);
  }

  /** Add bytes; returns the samples of the frames they complete, frame-major in DOF
   * order (length a multiple of num_dofs; empty when no frame is complete). */
  feed(data: Uint8Array): Int32Array {
    // 8.1 Decoding process: each complete unit is decoded before the next is split off
    const chunks: Int32Array[] = [];
    this.reader.push(data);
    for (let unit = this.reader.next(); unit !== null; unit = this.reader.next()) {
      this.decodeUnit(unit);
      const frames = this.takeFrames();
      if (frames) chunks.push(frames);
    }
    return concat(chunks);
  }

  /** The end of the input; returns the samples of any frames still held (none: every
   * frame is output after the end_of_stream unit). */
  finish(): Int32Array {
    // 8.1 The stream ends at a unit boundary and with end_of_stream
    this.reader.finish();
    if (!this.ended) {
      throw new BitstreamError("truncated", "stream has no end_of_stream unit", { path: this.path, byteOffset: this.reader.consumed });
    }
    return new Int32Array(0);
  }

  private decodeUnit(unit: Unit): void {
    // 8.1.1 Unit order: the sequence header first, nothing after end_of_stream
    if (this.ended) throw this.error(unit, "unit after end_of_stream", "syntax");
    if (this.seq === null && unit.unitType !== UNIT_SEQUENCE_HEADER) {
      throw this.error(unit, "the first unit is not a sequence_header", "syntax");
    }
    const info: UnitInfo = { type: unit.unitType, name: unitName(unit.unitType), offset: unit.offset,
                             size: unit.payloadOffset - unit.offset + unit.payload.length + crcBytes(unit.unitType) };
    this.units.push(info);
    this.dispatch(unit, info);
    this.checkIndex(unit);
  }

  private dispatch(unit: Unit, info: UnitInfo): void {
    switch (unit.unitType) {
      case UNIT_SEQUENCE_HEADER: return this.sequenceHeader(unit);
      case UNIT_POSTURE_TABLE:
      case UNIT_GESTURE_TABLE: info.group = this.table(unit, unit.unitType, unit.payload); return;
      case UNIT_TABLE_REF: info.group = this.tableRef(unit); return;
      case UNIT_SEGMENT_DATA: this.segmentData(unit, info); return;
      case UNIT_END_OF_STREAM: return this.endOfStream(unit);
      case UNIT_LAYOUT: return; // 8.1.2 A layout unit serves table files and libraries; in a stream it is skipped
      case UNIT_INDEX: return this.indexUnit(unit);
      default: return; // 8.1.2 A unit of a reserved type is skipped
    }
  }

  private indexUnit(unit: Unit): void {
    // 8.1.7 The index: at most one, before the first segment_data unit
    if (this.lastSegment !== null) throw this.error(unit, "an index unit after the first segment_data unit", "syntax");
    if (this.index !== null) throw this.error(unit, "a second index unit", "syntax");
    const r = new BitReader(unit.payload, "index", unit.payloadOffset);
    const points = parseIndex(r, this.seq!.level);
    this.expectEnd(r, unit);
    this.index = new IndexCheck(points, this.groups.length);
  }

  private checkIndex(unit: Unit): void {
    // 8.1.7 Each unit against the index once it is decoded; a decoder that starts at a
    // random access point has not seen the units the offsets count
    if (this.index === null || this.join) return;
    const segment = unit.unitType === UNIT_SEGMENT_DATA ? this.lastSegment : null;
    let problem = this.index.unit(unit.offset, segment);
    if (problem === null && unit.unitType === UNIT_END_OF_STREAM) problem = this.index.end();
    if (problem !== null) throw this.error(unit, problem, "syntax");
  }

  private sequenceHeader(unit: Unit): void {
    // 8.1.3 Sequence header: parse (the layout inline or named by hash), check (7.3),
    // bound unit sizes by MaxUnitSize
    if (this.seq !== null) throw this.error(unit, "a second sequence_header", "syntax");
    const r = new BitReader(unit.payload, "sequence_header", unit.payloadOffset);
    const h = parseSequenceHeader(r, (hash, L) => this.referencedLayout(unit, hash, L));
    this.expectEnd(r, unit);
    this.seq = sequenceInfo(h, unit);
    if (h.dictionary_hash) this.withDictionary(unit, h.dictionary_hash);
    this.reader.maxUnitSize = this.seq.level.MaxUnitSize;
    this.groups = this.seq.groups.map((g) => new GroupReconstruction(g));
  }

  private referencedLayout(unit: Unit, hash: Uint8Array, L: Level): LayoutSyntax {
    // 8.1.3 The one layout unit of the library whose SHA-256 begins with layout_hash
    const found = this.library.layoutsNamed(hash);
    if (found.length !== 1) {
      const what = found.length === 0 ? "is not available" : `names ${found.length} layouts of the library`;
      throw this.error(unit, `referenced layout ${TableLibrary.hashName(hash)} ${what}`, "missing_table");
    }
    const r = new BitReader(found[0].payload, "layout", 0);
    const layout = parseLayout(r, L);
    r.trailingBits();
    if (r.bitsLeft) throw this.error(unit, "the referenced layout has bytes after its syntax", "syntax");
    return layout;
  }

  private withDictionary(unit: Unit, hash: Uint8Array): void {
    // 7.3.6 The one gesture_table unit of the library whose SHA-256 begins with dictionary_hash,
    // parsed at the stream's level; each transform group keeps the columns of its DOFs
    const found = this.library.gestureTablesNamed(hash);
    if (found.length !== 1) {
      const what = found.length === 0 ? "is not available" : `names ${found.length} gesture tables of the library`;
      throw this.error(unit, `referenced dictionary ${TableLibrary.hashName(hash)} ${what}`, "missing_table");
    }
    const dictionary = parseDictionary(found[0].payload, this.seq!, unit);
    for (const g of this.seq!.groups) if (g.mode === MODE_TRANSFORM) g.dictionary = groupDictionary(dictionary, g.dofs);
  }

  private table(unit: Unit, unitType: number, payload: Uint8Array): number {
    // 8.1.4 A table unit replaces the group's table of its kind
    const posture = unitType === UNIT_POSTURE_TABLE;
    const [g, table] = parseTable(posture, payload, this.seq!, unit, unitName(unitType));
    if (table.kind === "posture") this.postureTables.set(g, table);
    else this.gestureTables.set(g, table);
    return g;
  }

  private tableRef(unit: Unit): number {
    // 8.1.4 Table references: the library's table of that SHA-256 and unit_type, at this place
    const r = new BitReader(unit.payload, "table_ref", unit.payloadOffset);
    const ref = parseTableRef(r);
    this.expectEnd(r, unit);
    const found = this.library.get(ref.ref_hash);
    if (found === undefined || found.unitType !== ref.ref_unit_type) {
      throw this.error(unit, `referenced table ${TableLibrary.hashName(ref.ref_hash).slice(0, 16)}... is not available`, "missing_table");
    }
    return this.table(unit, found.unitType, found.payload);
  }

  private segmentData(unit: Unit, info: UnitInfo): void {
    // 8.1.5 Segment data
    const seq = this.seq!;
    const r = new BitReader(unit.payload, "segment_data", unit.payloadOffset);
    const header = parseSegmentDataHeader(r, seq.level);
    const g = header.seg_group;
    if (g >= this.groups.length) throw this.error(unit, `seg_group ${g} but the sequence has ${this.groups.length} groups`, "range");
    info.group = g;
    info.segments = header.num_segments;
    const group = this.groups[g];
    const mode = group.group.mode;
    const first = header.first_frame;
    const rap = header.random_access === 1;
    this.lastSegment = { group: g, first, rap };
    this.checkContinuity(unit, group, first, rap);
    const posture = this.postureTables.get(g);
    const gesture = this.gestureTables.get(g);
    if (mode !== MODE_HYBRID && mode !== MODE_TRANSFORM && posture === undefined) {
      throw this.error(unit, `group ${g} has no posture table`, "missing_table");
    }
    if (mode === MODE_GESTURE && gesture === undefined) throw this.error(unit, `group ${g} has no gesture table`, "missing_table");
    if (rap) group.randomAccess(first);
    const start = r.pos >> 3;
    const dec = new RangeDecoder(r.remaining(), "segment_data", unit.payloadOffset + start);
    const lastFrame = (seq.numFrames ?? seq.level.MaxFrames) - 1;
    const payload = decodeSegmentPayload(dec, group.group, header.num_segments, rap,
      posture ? posture.entries.length : 0, gesture ? gesture.entries.length : 0, lastFrame - first, group.transform);
    // 8.2.1 / 8.2.2 The initial sample, then each segment in order
    if (payload.initialIndex !== null) group.start(first, posture!.entries[payload.initialIndex].slice());
    else if (payload.initialValues !== null) group.start(first, payload.initialValues);
    for (const segment of payload.segments) group.addSegment(segment, posture, gesture);
    this.checkSkew(unit);
  }

  private checkContinuity(unit: Unit, group: GroupReconstruction, first: number, rap: boolean): void {
    // 8.1.5 A group's units continue where its previous unit ended (first_frame is the
    // frame of its last sample); its first unit is a random access point at frame 0, or,
    // for a decoder that starts at a random access point, at that point's frame
    const g = group.group.index;
    if (group.nextFrame === 0) {
      if (!rap) throw this.error(unit, `the first unit of group ${g} is not a random access point`, "syntax");
      if (first !== 0 && !this.join) throw this.error(unit, `the first unit of group ${g} starts at frame ${first}, not 0`, "syntax");
      if (first !== 0) this.joinAt(unit, first);
      return;
    }
    if (first !== group.nextFrame - 1) {
      throw this.error(unit, `first_frame ${first} does not continue group ${g} (expected ${group.nextFrame - 1})`, "syntax");
    }
  }

  private joinAt(unit: Unit, first: number): void {
    // 8.1.5 Starting at a random access point: every group starts at its frame, and
    // output begins with the frame after it
    if (this.framesOut !== 0 && this.framesOut !== first + 1) {
      throw this.error(unit, `groups start at different random access points (${first} and ${this.framesOut - 1})`, "syntax");
    }
    this.framesOut = first + 1;
  }

  private checkSkew(unit: Unit): void {
    // 8.1.5 No group's next_frame exceeds another's by more than MaxGroupSkew (joining,
    // groups not yet started are left out)
    let lo = Infinity, hi = -Infinity;
    for (const g of this.groups) {
      if (this.join && g.nextFrame === 0) continue;
      lo = Math.min(lo, g.nextFrame);
      hi = Math.max(hi, g.nextFrame);
    }
    const skew = this.seq!.level.MaxGroupSkew;
    if (hi - lo > skew) throw this.error(unit, `group frames differ by ${hi - lo}, more than MaxGroupSkew ${skew}`, "level");
  }

  private endOfStream(unit: Unit): void {
    // 8.1.6 End of stream: an empty payload; every group finishes at the same frame (num_frames)
    if (unit.payload.length) throw this.error(unit, "end_of_stream payload is not empty", "syntax");
    const ends = new Set<number>();
    for (const g of this.groups) {
      g.finish();
      ends.add(g.nextFrame);
    }
    if (ends.size !== 1 || ends.has(0)) {
      throw this.error(unit, `groups end at different frames: ${[...ends].sort((a, b) => a - b).map((e) => e - 1).join(", ")}`, "syntax");
    }
    const frames = [...ends][0];
    const n = this.seq!.numFrames;
    if (n !== null && frames !== n) throw this.error(unit, `groups end at frame ${frames - 1}, num_frames is ${n}`, "syntax");
    this.ended = true;
  }

  private takeFrames(): Int32Array | null {
    // 8.7 Output: the frames every group has reconstructed and not yet output, in DOF order
    if (this.seq === null) return null;
    let until = Infinity;
    for (const g of this.groups) until = Math.min(until, g.availableUntil);
    const ready = until - this.framesOut;
    if (ready <= 0) return null;
    const D = this.seq.dofNames.length;
    const out = new Int32Array(ready * D);
    for (const g of this.groups) g.take(ready, out, D);
    this.framesOut += ready;
    return out;
  }

  private expectEnd(r: BitReader, unit: Unit): void {
    // 8.1 Bytes of a header, table or table_ref payload after its trailing bits are a syntax error
    if (r.bitsLeft) throw this.error(unit, `${r.bitsLeft >> 3} bytes after the end of the syntax`, "syntax");
  }

  private error(unit: Unit, message: string, cls: ErrorClass): BitstreamError {
    return new BitstreamError(cls, message, { path: this.path, byteOffset: unit.offset, unit: unitName(unit.unitType) });
  }
}

/** One array of the chunks' samples, in order. */
export function concat(chunks: Int32Array[]): Int32Array {
  if (chunks.length === 1) return chunks[0];
  let n = 0;
  for (const c of chunks) n += c.length;
  const out = new Int32Array(n);
  n = 0;
  for (const c of chunks) {
    out.set(c, n);
    n += c.length;
  }
  return out;
}
