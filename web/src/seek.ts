// Decoding from a random access point (8.1.5), informative: the points come
// from the index unit (6.9) when the stream has one, else from the headers of
// its segment_data units; a decoder started at the last point before frame N
// outputs frames N onward exactly as a decode from the start does.

import { LEVELS } from "./levels.js";
import { BitReader } from "./syntax/bits.js";
import { parseIndex } from "./syntax/index_unit.js";
import { parseSegmentDataHeader } from "./syntax/segment_data_header.js";
import { UnitReader, UNIT_INDEX, UNIT_SEGMENT_DATA, type Unit } from "./syntax/units.js";

export interface AccessPoint {
  frame: number;   // decoding from it outputs frame + 1 onward (frame 0: from 0)
  offset: number;  // byte offset of its first unit
}

const TOP = LEVELS[3];

/** Every unit of a stream, from their headers (the payloads are not decoded). */
export function units(data: Uint8Array): Unit[] {
  const reader = new UnitReader();
  reader.push(data);
  const out: Unit[] = [];
  for (let u = reader.next(); u !== null; u = reader.next()) out.push(u);
  return out;
}

/** Every random access point of a stream, frame 0 first; `all`: units(data), when the caller has it. */
export function accessPoints(data: Uint8Array, all: Unit[] = units(data)): AccessPoint[] {
  const first = all.find((u) => u.unitType === UNIT_SEGMENT_DATA);
  const index = all.find((u) => u.unitType === UNIT_INDEX && first !== undefined && u.offset < first.offset);
  if (first !== undefined && index !== undefined) {
    const points: AccessPoint[] = [{ frame: 0, offset: first.offset }];
    let frame = 0;
    let offset = 0;
    for (const p of parseIndex(new BitReader(index.payload, "index", index.payloadOffset), TOP)) {
      frame += p.point_frame_delta;
      offset += p.point_offset_delta;
      points.push({ frame, offset: first.offset + offset });
    }
    return points;
  }
  const byFrame = new Map<number, Map<number, number>>();   // frame -> group -> first offset
  for (const u of all) {
    if (u.unitType !== UNIT_SEGMENT_DATA) continue;
    const h = parseSegmentDataHeader(new BitReader(u.payload, "segment_data", u.payloadOffset), TOP);
    if (!h.random_access) continue;
    const groups = byFrame.get(h.first_frame) ?? new Map<number, number>();
    if (!groups.has(h.seg_group)) groups.set(h.seg_group, u.offset);
    byFrame.set(h.first_frame, groups);
  }
  const frames = [...byFrame.keys()].sort((a, b) => a - b);
  if (!frames.length) return [];
  const count = byFrame.get(frames[0])!.size;
  return frames.filter((f) => byFrame.get(f)!.size === count)
    .map((f) => ({ frame: f, offset: Math.min(...byFrame.get(f)!.values()) }));
}

/** The stream a decoder that joins at `point` reads: the units before the first
 * segment_data unit, then those from the point on; and the first frame it outputs. */
export function joinedStream(data: Uint8Array, start: number): { bytes: Uint8Array; first: number; join: boolean } {
  const points = accessPoints(data);
  const usable = points.filter((p) => p.frame === 0 || p.frame < start);
  if (!usable.length) throw new Error("the stream has no random access point");
  const point = usable[usable.length - 1];
  const headEnd = points[0].offset;
  if (point.frame === 0) return { bytes: data, first: 0, join: false };
  const bytes = new Uint8Array(headEnd + data.length - point.offset);
  bytes.set(data.subarray(0, headEnd), 0);
  bytes.set(data.subarray(point.offset), headEnd);
  return { bytes, first: point.frame + 1, join: true };
}
