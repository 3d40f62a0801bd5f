// 8.2 Group reconstruction: a group's segments become samples in frame order.
// A posture group runs one segment behind its input (8.4.1): the slope at a key
// needs the key after it.
//
// The reconstructed frames not yet output ("ready") are kept in one flat
// buffer, frame-major, K samples a frame, so that reconstruction allocates
// nothing per frame.

import { Clip3, WrapDiff } from "../conventions.js";
import { MODE_POSTURE, MODE_TRANSFORM, SAMPLE_MAX, SAMPLE_MIN } from "../levels.js";
import { fallbackSegment, gestureSegment } from "./gesture.js";
import { hybridSegment } from "./hybrid.js";
import { endSlope, hermiteSegment, keySlope } from "./posture.js";
import { KIND_FALLBACK, KIND_GESTURE, KIND_POSTURE, KIND_TRANSFORM, type Segment } from "./segments.js";
import { History, TransformState, transformSegment } from "./transform.js";
import type { GroupInfo } from "./sequence.js";
import type { GestureTable, PostureTable } from "./tables.js";

interface Key {
  frame: number;
  values: Int32Array;
}

export class GroupReconstruction {
  nextFrame = 0;                      // the first frame not yet coded
  readyStart = 0;                     // frame of the first ready frame
  last: Int32Array | null = null;     // the sample at frame nextFrame - 1
  private buf: Int32Array;            // ready frames: buf[(head + i) K + j] is frame readyStart + i
  private head = 0;
  private count = 0;
  private keys: Key[] = [];           // posture mode: at most three keys
  private pendingSlope: Float64Array | null = null;
  transform: TransformState | null = null; // transform mode: contexts across units (9.9.1)
  private readonly history: History | null;  // transform mode: the samples a prediction reads (8.8.4)
  private readonly K: number;

  constructor(readonly group: GroupInfo) {
    // 8.2 Group state, set when the sequence header is decoded
    this.K = group.dofs.length;
    this.buf = new Int32Array(this.K * 256);
    this.history = group.mode === MODE_TRANSFORM ? new History(this.K) : null;
  }

  /** Room for n more frames at the end of ready; returns the offset of the first. */
  private reserve(n: number): number {
    const K = this.K;
    if ((this.head + this.count + n) * K > this.buf.length) {
      const needed = (this.count + n) * K;
      const target = needed * 2 > this.buf.length ? new Int32Array(Math.max(needed * 2, this.buf.length)) : this.buf;
      if (target === this.buf) this.buf.copyWithin(0, this.head * K, (this.head + this.count) * K);
      else target.set(this.buf.subarray(this.head * K, (this.head + this.count) * K));
      this.buf = target;
      this.head = 0;
    }
    return (this.head + this.count) * K;
  }

  private appended(n: number): void {
    this.count += n;
    const end = (this.head + this.count) * this.K;
    this.last = this.buf.slice(end - this.K, end);
  }

  randomAccess(firstFrame: number): void {
    // 8.2.1 A random access point: finish what earlier units left (the last posture
    // segment, as at the end of the stream), then forget every other state
    if (this.nextFrame > 0) this.finish();
    else this.readyStart = firstFrame > 0 ? firstFrame + 1 : 0; // a decoder starting here (8.1.5)
    this.keys = [];
    this.pendingSlope = null;
    if (this.group.mode === MODE_TRANSFORM) {
      this.transform = new TransformState(this.K);
      this.history!.clear();
    }
  }

  start(firstFrame: number, values: Int32Array): void {
    // 8.2.1 Initial sample at first_frame: last and the first posture key; output only at
    // frame 0 (at a later random access point that frame is output already, or, by a
    // decoder that starts there, not at all)
    if (firstFrame === 0) {
      this.buf.set(values, this.reserve(1));
      this.appended(1);
    }
    this.last = values.slice();
    this.nextFrame = firstFrame + 1;
    if (this.group.mode === MODE_POSTURE) this.keys = [{ frame: firstFrame, values }];
    this.history?.push(values, 0, 1);
  }

  addSegment(segment: Segment, posture: PostureTable | undefined, gesture: GestureTable | undefined): void {
    // 8.2.2 Segment reconstruction, by segment kind
    const lag = segment.lag;
    if (segment.kind === KIND_POSTURE) {
      this.addKey(this.nextFrame - 1 + lag, posture!.entries[segment.index]);
    } else {
      const base = this.reserve(lag);
      if (segment.kind === KIND_GESTURE) {
        gestureSegment(gesture!.entries[segment.index], this.last!, lag, this.group.blendLength, this.group.turns, this.buf, base);
      } else if (segment.kind === KIND_FALLBACK) {
        fallbackSegment(posture!.entries[segment.index], this.last!, lag, this.group.turns, this.buf, base);
      } else if (segment.kind === KIND_TRANSFORM) {
        transformSegment(this.last!, segment.coeffs, lag, this.buf, base, this.history, segment.distance,
          this.group.dictionary, segment.entry ?? -1, segment.offset ?? 0);
        this.history!.push(this.buf, base, lag);
      } else {
        hybridSegment(this.last!, segment.coeffs, lag, this.group.blendLength, this.buf, base);
      }
      this.appended(lag);
    }
    this.nextFrame += lag;
  }

  private addKey(frame: number, entry: Int32Array): void {
    // 8.4.1 Posture keys: the entry moved by whole turns next to the previous key; once three
    // keys are known the segment from the first to the second is reconstructed
    const prev = this.keys[this.keys.length - 1].values;
    const turns = this.group.turns;
    const K = this.K;
    const values = new Int32Array(K);
    for (let j = 0; j < K; j++) {
      values[j] = turns[j] === 0 ? entry[j] : Clip3(SAMPLE_MIN, SAMPLE_MAX, prev[j] + WrapDiff(entry[j] - prev[j], turns[j]));
    }
    this.keys.push({ frame, values });
    if (this.keys.length === 3) {
      const [k0, k1, k2] = this.keys;
      const slope = new Float64Array(K);
      const r1 = k1.frame - k0.frame, r2 = k2.frame - k1.frame;
      for (let j = 0; j < K; j++) slope[j] = keySlope(k0.values[j], k1.values[j], k2.values[j], r1, r2);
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
    const base = this.reserve(lag);
    hermiteSegment(k0.values, k1.values, this.pendingSlope, slopeEnd, lag, this.buf, base);
    this.count += lag;  // `last` stays the newest key, which posture mode keeps ahead of ready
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
    return this.readyStart + this.count;
  }

  /** Move the next n ready frames into out (D samples a frame, from frame offset 0),
   * each sample j to DOF group_dof[j] (8.7). */
  take(n: number, out: Int32Array, D: number): void {
    const K = this.K;
    const dofs = this.group.dofs;
    const buf = this.buf;
    let src = this.head * K;
    for (let i = 0; i < n; i++) {
      const row = i * D;
      for (let j = 0; j < K; j++) out[row + dofs[j]] = buf[src + j];
      src += K;
    }
    this.head += n;
    this.count -= n;
    this.readyStart += n;
  }
}
