// 8.1.7 The index unit: every point it lists is where it says. A segment_data unit
// starts at the point's byte offset (counted from the first segment_data unit),
// marked random_access at the point's frame, and every other group's first unit
// after it is one too.

import type { IndexPoint } from "../syntax/index_unit.js";

export interface SegmentHeader { group: number; first: number; rap: boolean }

export class IndexCheck {
  private readonly points: [number, number][] = [];   // (frame, offset from the first segment_data unit)
  private base: number | null = null;
  private next = 0;
  private waiting = new Set<number>();

  constructor(deltas: IndexPoint[], private readonly numGroups: number) {
    // 7.9 Each point's frame and offset accumulate the deltas from frame 0 and offset 0
    let frame = 0;
    let offset = 0;
    for (const p of deltas) {
      frame += p.point_frame_delta;
      offset += p.point_offset_delta;
      this.points.push([frame, offset]);
    }
  }

  /** One unit at stream byte `offset` (`segment` null for a unit of another type);
   * a message when it breaks the index. */
  unit(offset: number, segment: SegmentHeader | null): string | null {
    if (this.base === null) {
      if (segment === null) return null; // units before the first segment_data unit are not indexed
      this.base = offset;
    }
    const at = offset - this.base;
    if (segment !== null && this.waiting.has(segment.group)) {
      const frame = this.points[this.next - 1][0];
      if (!segment.rap || segment.first !== frame) {
        return `group ${segment.group}'s first unit after index point ${this.next - 1} is not a random access point at frame ${frame}`;
      }
      this.waiting.delete(segment.group);
    }
    if (this.next === this.points.length || at < this.points[this.next][1]) return null;
    const [frame, where] = this.points[this.next];
    if (at > where) {
      return `index point ${this.next} names byte ${where} after the first segment_data unit, which is not the start of a unit`;
    }
    if (this.waiting.size) return `group ${Math.min(...this.waiting)} has no unit at index point ${this.next - 1} before the next point`;
    if (segment === null || !segment.rap || segment.first !== frame) {
      return `index point ${this.next} names a unit that is not a random access point at frame ${frame}`;
    }
    this.waiting = new Set([...Array(this.numGroups).keys()].filter((g) => g !== segment.group));
    this.next += 1;
    return null;
  }

  /** At end_of_stream: every point reached, and every group seen at the last. */
  end(): string | null {
    if (this.next < this.points.length) return `index point ${this.next} names byte ${this.points[this.next][1]}, past the last unit`;
    if (this.waiting.size) return `group ${Math.min(...this.waiting)} has no unit at index point ${this.next - 1}`;
    return null;
  }
}
