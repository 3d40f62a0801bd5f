// The decoded motion as joint positions, and its error against the reference
// (informative), filled in one random access interval at a time as the
// IntervalDecoder decodes them: a frame not decoded yet has no pose.

import type { IntervalDecoder } from "./intervals.js";
import { forwardKinematics, type SkeletonJoint } from "./skeleton.js";

export class PosedMotion {
  readonly positions: Float32Array | null;     // frames x points x 3
  readonly jointErrors: Float32Array | null;   // frames x points, against the reference
  readonly frameErrors: Float32Array | null;   // frames: mean over the points
  errorScale = 1;
  private readonly steps: number[];
  private readonly filled: boolean[];

  constructor(readonly motion: IntervalDecoder, readonly joints: SkeletonJoint[] | null, readonly points: number,
              readonly reference: Float32Array | null, readonly referenceFrames: number) {
    this.steps = motion.header.dofSteps.map(([m, e]) => m * 10 ** e);
    this.positions = joints ? new Float32Array(motion.frames * points * 3) : null;
    const compared = joints !== null && reference !== null;
    this.jointErrors = compared ? new Float32Array(motion.frames * points) : null;
    this.frameErrors = compared ? new Float32Array(motion.frames) : null;
    this.filled = motion.points.map(() => false);
  }

  /** Pose (and compare) the frames of interval i, once it is decoded. */
  fill(i: number): void {
    if (this.filled[i] || !this.motion.isDecoded(i)) return;
    this.filled[i] = true;
    if (!this.positions || !this.joints) return;
    const [first, last] = this.motion.range(i);
    const frames = last - first + 1, dofs = this.motion.dofs;
    const samples = this.motion.samples.subarray(first * dofs, (last + 1) * dofs);
    const values = Float64Array.from(samples, (s, k) => s * this.steps[k % dofs]);
    this.positions.set(forwardKinematics(this.joints, values, frames, dofs), first * this.points * 3);
    if (this.reference && this.jointErrors && this.frameErrors) {
      for (let f = first; f <= Math.min(last, this.referenceFrames - 1); f++) this.compare(f);
      this.errorScale = Math.max(this.percentile(0.99), 1e-9);
    }
  }

  /** Positions of the frames of interval i alone (for the camera's first framing). */
  intervalPositions(i: number): Float32Array | null {
    if (!this.positions) return null;
    const [first, last] = this.motion.range(i);
    return this.positions.subarray(first * this.points * 3, (last + 1) * this.points * 3);
  }

  private compare(f: number): void {
    const a = this.positions!, b = this.reference!, n = this.points;
    let sum = 0;
    for (let p = 0; p < n; p++) {
      const o = (f * n + p) * 3;
      const e = Math.hypot(a[o] - b[o], a[o + 1] - b[o + 1], a[o + 2] - b[o + 2]);
      this.jointErrors![f * n + p] = e;
      sum += e;
    }
    this.frameErrors![f] = sum / n;
  }

  /** The q-quantile of the joint errors of the frames posed so far. */
  private percentile(q: number): number {
    const seen: number[] = [];
    this.motion.points.forEach((_, i) => {
      if (!this.filled[i]) return;
      const [first, last] = this.motion.range(i);
      const end = Math.min(last, this.referenceFrames - 1);
      for (let k = first * this.points; k < (end + 1) * this.points; k++) seen.push(this.jointErrors![k]);
    });
    seen.sort((x, y) => x - y);
    return seen.length ? seen[Math.min(seen.length - 1, Math.floor(q * seen.length))] : 0;
  }
}
