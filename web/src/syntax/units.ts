// The unit layer (clause 6.1; splitting in 8.1): the signature, then units of
// unit_type u(8), unit_size leb128 (at most 4 code bytes), payload, unit_crc u(32) (none in end_of_stream).

import { BitstreamError } from "../errors.js";
import { crc32 } from "./crc32.js";

export const STREAM_SIGNATURE = Uint8Array.of(0x4d, 0x42, 0x4d, 0x43); // "MBMC"
export const MAX_SIZE_CODE_BYTES = 4;
// 7.1 Before the sequence header fixes the level, unit sizes are at most 2^24.
export const ABSOLUTE_MAX_UNIT_SIZE = 2 ** 24;

// 6.1 unit_type values
export const UNIT_SEQUENCE_HEADER = 0x01;
export const UNIT_POSTURE_TABLE = 0x02;
export const UNIT_GESTURE_TABLE = 0x03;
export const UNIT_TABLE_REF = 0x04;
export const UNIT_LAYOUT = 0x05;
export const UNIT_INDEX = 0x06;
export const UNIT_SEGMENT_DATA = 0x10;
export const UNIT_END_OF_STREAM = 0x1f;

export function crcBytes(unitType: number): number {
  // 6.1 Bytes of unit_crc: 4, none in an end_of_stream unit
  return unitType === UNIT_END_OF_STREAM ? 0 : 4;
}
const UNIT_NAMES: Record<number, string> = {
  [UNIT_SEQUENCE_HEADER]: "sequence_header",
  [UNIT_POSTURE_TABLE]: "posture_table",
  [UNIT_GESTURE_TABLE]: "gesture_table",
  [UNIT_TABLE_REF]: "table_ref",
  [UNIT_LAYOUT]: "layout",
  [UNIT_INDEX]: "index",
  [UNIT_SEGMENT_DATA]: "segment_data",
  [UNIT_END_OF_STREAM]: "end_of_stream",
};

export function unitName(unitType: number): string {
  return UNIT_NAMES[unitType] ?? `unknown_0x${unitType.toString(16).padStart(2, "0")}`;
}

export interface Unit {
  unitType: number;
  payload: Uint8Array;
  offset: number;         // stream offset of the unit's first byte
  payloadOffset: number;  // stream offset of its payload
}

/** Splits a stream into units; bytes may arrive in chunks of any size. */
export class UnitReader {
  private buffer = new Uint8Array(0);
  private start = 0;          // buffer[start:] is not yet split into units
  private end = 0;            // buffer[end:] is free space
  consumed = 0;               // stream offset of buffer[start]
  private signatureSeen = false;
  maxUnitSize = ABSOLUTE_MAX_UNIT_SIZE;

  constructor(private readonly path?: string) {}

  /** Add bytes. Call next() until it returns null to take the units they complete,
   * decoding each before taking the next (the header lowers maxUnitSize). */
  push(data: Uint8Array): void {
    // 6.2 Stream: the signature, then units
    const live = this.end - this.start;
    if (this.end + data.length > this.buffer.length) {
      const grown = new Uint8Array(Math.max(live + data.length, 2 * live, 1024));
      grown.set(this.buffer.subarray(this.start, this.end));
      this.buffer = grown;
      this.start = 0;
      this.end = live;
    }
    this.buffer.set(data, this.end);
    this.end += data.length;
  }

  next(): Unit | null {
    // 8.1 Splitting the stream into units: header, size limit, payload, CRC check
    if (!this.signatureSeen) {
      if (this.end - this.start < 4) return null;
      for (let i = 0; i < 4; i++) {
        if (this.buffer[this.start + i] !== STREAM_SIGNATURE[i]) {
          throw new BitstreamError("syntax", "stream does not start with the signature 'MBMC'",
            { path: this.path, byteOffset: 0, element: "signature" });
        }
      }
      this.drop(4);
      this.signatureSeen = true;
    }
    const base = this.start;
    const avail = this.end - base;
    if (avail < 1) return null;
    const unitType = this.buffer[base];
    // 6.1 unit_size: leb128, least significant 7-bit group first, at most 4 bytes
    let size = 0;
    let headLen = 0;
    for (let n = 1; n <= MAX_SIZE_CODE_BYTES; n++) {
      if (n >= avail) return null;
      const byte = this.buffer[base + n];
      size += (byte & 0x7f) * 2 ** (7 * (n - 1));
      if (byte < 0x80) {
        headLen = 1 + n;
        break;
      }
    }
    if (headLen === 0) {
      throw new BitstreamError("syntax", `unit_size code is longer than ${MAX_SIZE_CODE_BYTES} bytes`,
        { path: this.path, byteOffset: this.consumed + 1, unit: unitName(unitType), element: "unit_size" });
    }
    const offset = this.consumed;
    if (size > this.maxUnitSize) {
      throw new BitstreamError("level", `unit_size ${size} exceeds the limit ${this.maxUnitSize}`,
        { path: this.path, byteOffset: offset + 1, unit: unitName(unitType), element: "unit_size" });
    }
    const crcLen = crcBytes(unitType);
    const total = headLen + size + crcLen;
    if (avail < total) return null;
    const crcAt = base + headLen + size;
    const b = this.buffer;
    const stored = ((b[crcAt] << 24) | (b[crcAt + 1] << 16) | (b[crcAt + 2] << 8) | b[crcAt + 3]) >>> 0;
    if (crcLen && stored !== crc32(b, 0, base, crcAt)) {
      throw new BitstreamError("crc", `unit_crc mismatch (stored 0x${stored.toString(16).padStart(8, "0")})`,
        { path: this.path, byteOffset: offset + headLen + size, unit: unitName(unitType), element: "unit_crc" });
    }
    // A copy: the buffer is reused, the payload may be kept (a table's bytes in a library).
    const payload = b.slice(base + headLen, crcAt);
    this.drop(total);
    return { unitType, payload, offset, payloadOffset: offset + headLen };
  }

  private drop(n: number): void {
    this.start += n;
    this.consumed += n;
  }

  /** The end of the input: leftover bytes are a truncated unit. */
  finish(): void {
    // 8.1 A stream ends at a unit boundary
    if (!this.signatureSeen) {
      throw new BitstreamError("truncated", "stream is shorter than its signature",
        { path: this.path, byteOffset: this.consumed });
    }
    const left = this.end - this.start;
    if (left) {
      throw new BitstreamError("truncated", `stream ends inside a unit (${left} bytes left over)`,
        { path: this.path, byteOffset: this.consumed, unit: unitName(this.buffer[this.start]) });
    }
  }
}

/** Every unit of a whole stream (for table files). */
export function splitUnits(data: Uint8Array, path?: string): Unit[] {
  const reader = new UnitReader(path);
  reader.push(data);
  const units: Unit[] = [];
  for (let u = reader.next(); u !== null; u = reader.next()) units.push(u);
  reader.finish();
  return units;
}
