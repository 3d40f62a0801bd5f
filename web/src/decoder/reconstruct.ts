// 8.2 Group reconstruction: a group's segments become samples in frame order.
// A posture group runs one segment behind its input (8.4.1): the slope at a key
// needs the key after it.

import { Clip3, WrapDiff } from "../conventions.js";
import { MODE_POSTURE, SAMPLE_MAX, SAMPLE_MIN } from "../levels.js";
import { fallbackSegment, gestureSegment } from "./gesture.js";
import { hybridSegment } from "./hybrid.js";
import { endSlope, hermiteSegment, keySlope } from "./posture.js";
import { KIND_FALLBACK, KIND_GESTURE, KIND_POSTURE, type Segment } from "./segments.js";
import type { GroupInfo } from "./sequence.js";
import type { GestureTable, PostureTable } from "./tables.js";

interface Key {
  frame: number;
  values: Int32Array;
}

export class GroupReconstruction {
  nextFrame = 0;              // the first frame not yet coded
  private ready: Int32Array[] = [];   // reconstructed frames not yet output
  private readyHead = 0;      // ready[readyHead] is frame readyStart
  readyStart = 0;
  last: Int32Array | null = null;     // the sample at frame nextFrame - 1
  private keys: Key[] = [];           // posture mode: at most three keys
  private pendingSlope: Float64Array | null = null;
  private readonly K: number;

  constructor(readonly group: GroupInfo) {
    // 8.2 Group state, set when the sequence header is decoded
    this.K = group.dofs.length;
  }

  start(values: Int32Array): void {
    // 8.2.1 Initial sample (frame 0): last, the first ready frame, the first posture key
    this.last = values;
    this.nextFrame = 1;
    this.ready.push(values);
    if (this.group.mode === MODE_POSTURE) this.keys = [{ frame: 0, values }];
  }

  addSegment(segment: Segment, posture: PostureTable | undefined, gesture: GestureTable | undefined): void {
    // 8.2.2 Segment reconstruction, by segment kind
    const lag = segment.lag;
    if (segment.kind === KIND_POSTURE) {
      this.addKey(this.nextFrame - 1 + lag, posture!.entries[segment.index]);
    } else {
      const rows = this.newRows(lag);
      if (segment.kind === KIND_GESTURE) {
        gestureSegment(gesture!.entries[segment.index], this.last!, lag, this.group.blendLength, this.group.turns, rows);
      } else if (segment.kind === KIND_FALLBACK) {
        fallbackSegment(posture!.entries[segment.index], this.last!, lag, this.group.turns, rows);
      } else {
        hybridSegment(this.last!, segment.coeffs, lag, this.group.blendLength, rows);
      }
      for (const row of rows) this.ready.push(row);
      this.last = rows[lag - 1];
    }
    this.nextFrame += lag;
  }

  private newRows(count: number): Int32Array[] {
    const rows: Int32Array[] = new Array(count);
    for (let i = 0; i < count; i++) rows[i] = new Int32Array(this.K);
    return rows;
  }

  private addKey(frame: number, entry: Int32Array): void {
    // 8.4.1 Posture keys: the entry moved by whole turns next to the previous key; once three
    // keys are known the segment from the first to the second is reconstructed
    const prev = this.keys[this.keys.length - 1].values;
    const turns = this.group.turns;
    const values = new Int32Array(this.K);
    for (let j = 0; j < this.K; j++) values[j] = Clip3(SAMPLE_MIN, SAMPLE_MAX, prev[j] + WrapDiff(entry[j] - prev[j], turns[j]));
    this.keys.push({ frame, values });
    if (this.keys.length === 3) {
      const [k0, k1, k2] = this.keys;
      const slope = new Float64Array(this.K);
      for (let j = 0; j < this.K; j++) {
        slope[j] = keySlope(k0.values[j], k1.values[j], k2.values[j], k1.frame - k0.frame, k2.frame - k1.frame);
      }
      this.postureSegment(slope);
      this.keys.shift();
    }
    this.last = values;
  }

  private postureSegment(slopeEnd: Float64Array): void {
    // 8.4.1 Reconstruct keys[0] -> keys[1] with pending_slope (the one-sided slope at the
    // group's first key) and the slope given at keys[1]
    const [k0, k1] = this.keys;
    const lag = k1.frame - k0.frame;
    if (this.pendingSlope === null) {
      this.pendingSlope = new Float64Array(this.K);
      for (let j = 0; j < this.K; j++) this.pendingSlope[j] = endSlope(k0.values[j], k1.values[j], lag);
    }
    const rows = this.newRows(lag);
    hermiteSegment(k0.values, k1.values, this.pendingSlope, slopeEnd, lag, rows);
    for (const row of rows) this.ready.push(row);
    this.pendingSlope = slopeEnd;
  }

  finish(): void {
    // 8.4.3 At end_of_stream the last posture segment uses the one-sided slope at the last key
    if (this.group.mode === MODE_POSTURE && this.keys.length === 2) {
      const [k0, k1] = this.keys;
      const slope = new Float64Array(this.K);
      for (let j = 0; j < this.K; j++) slope[j] = endSlope(k0.values[j], k1.values[j], k1.frame - k0.frame);
      this.postureSegment(slope);
      this.keys.shift();
    }
  }

  /** Frames before this one are reconstructed. */
  get availableUntil(): number {
    return this.readyStart + this.ready.length - this.readyHead;
  }

  /** The next `count` reconstructed frames, removed from ready. */
  take(count: number): Int32Array[] {
    const rows = this.ready.slice(this.readyHead, this.readyHead + count);
    this.readyHead += count;
    this.readyStart += count;
    if (this.readyHead > 1024 && this.readyHead * 2 > this.ready.length) {
      this.ready = this.ready.slice(this.readyHead);
      this.readyHead = 0;
    }
    return rows;
  }
}
