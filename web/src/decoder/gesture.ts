// 8.5 Gesture mode: the time warp (8.5.3), the gesture segment (8.5.4) and the
// posture fallback (8.5.5).

import { Clip3, WrapDiff } from "../conventions.js";
import { SAMPLE_MAX, SAMPLE_MIN } from "../levels.js";
import { mix, windowWeight } from "./window.js";

export function warpSample(column: Int32Array, k: number, lag: number): number {
  // 8.5.3 Time warp: column linearly interpolated at k (L - 1) / lag in units of 2^-16;
  // (k (L - 1)) << 16 < 2^32 and (c[i+1] - c[i]) f < 2^40 are exact in a double
  const L = column.length;
  const x = Math.floor((k * (L - 1) * 65536) / lag);
  const i = Math.floor(x / 65536);
  const f = x - i * 65536;
  if (i >= L - 1) return column[L - 1];
  return column[i] + Math.floor(((column[i + 1] - column[i]) * f + 32768) / 65536);
}

/** 8.5.4 Frames 1 .. lag of a gesture segment (entry[j] is DOF j's column); frame k goes
 * to out[base + (k - 1) K ..]. */
export function gestureSegment(entry: Int32Array[], prev: Int32Array, lag: number, blendLength: number,
                               turns: number[], out: Int32Array, base: number): void {
  // 8.5.4 Gesture segment: the warped entry, moved by whole turns next to prev, plus the
  // remaining start offset o_j faded out by the window over the first blend_length frames
  const K = prev.length;
  const offsets = new Float64Array(K);
  const shifts = new Float64Array(K);
  for (let j = 0; j < K; j++) {
    offsets[j] = WrapDiff(prev[j] - entry[j][0], turns[j]);
    shifts[j] = prev[j] - entry[j][0] - offsets[j];
  }
  for (let k = 1; k <= lag; k++) {
    const weight = k < blendLength ? windowWeight(k, blendLength) : 0;
    const row = base + (k - 1) * K;
    for (let j = 0; j < K; j++) {
      const value = warpSample(entry[j], k, lag) + shifts[j] + Math.floor((offsets[j] * weight + 16384) / 32768);
      out[row + j] = Clip3(SAMPLE_MIN, SAMPLE_MAX, value);
    }
  }
}

/** 8.5.5 Frames 1 .. lag of a posture fallback towards target, into out from base. */
export function fallbackSegment(target: Int32Array, prev: Int32Array, lag: number, turns: number[],
                                out: Int32Array, base: number): void {
  // 8.5.5 Posture fallback: mix(prev, near, W(k, lag)) with near the target moved by whole
  // turns next to prev (seed eq. 8-10)
  const K = prev.length;
  const near = new Float64Array(K);
  for (let j = 0; j < K; j++) near[j] = Clip3(SAMPLE_MIN, SAMPLE_MAX, prev[j] + WrapDiff(target[j] - prev[j], turns[j]));
  for (let k = 1; k <= lag; k++) {
    const w = windowWeight(k, lag);
    const row = base + (k - 1) * K;
    for (let j = 0; j < K; j++) out[row + j] = mix(prev[j], near[j], w);
  }
}
