// 8.4 Posture mode: slopes at the keys (8.4.2, 8.4.3) and the Hermite segment
// between two keys (8.4.4).
//
// Widths (Table 4.8 for this decoder's T_BITS = 20): |slope| < 2^32, tangent =
// slope x lag < 2^42, so the Hermite sum h01 d + h10 T0 + h11 T1 can reach about
// 2^61. Plain numbers are exact below 2^53; each DOF of a segment is checked
// against that bound once and computed with BigInt only when it could exceed it.

import { Clip3, RoundDiv } from "../conventions.js";
import { SAMPLE_MAX, SAMPLE_MIN } from "../levels.js";

export const SLOPE_BITS = 8;  // slopes in units of 2^-8 sample per frame
export const T_BITS = 20;     // the Hermite parameter t in units of 2^-20 (see the report on 8.4.4)
const SLOPE_ONE = 2 ** SLOPE_BITS;
const T_ONE = 2 ** T_BITS;
const SUM_SHIFT = T_BITS + SLOPE_BITS;   // Round2(sum, 28)
const SUM_ONE = 2 ** SUM_SHIFT;
const SUM_HALF = 2 ** (SUM_SHIFT - 1);
const EXACT = 2 ** 50;                   // operands below this keep every step exact in a double

function roundDivBig(a: bigint, b: bigint): bigint {
  // 4.6.2 RoundDiv on BigInt, for the rare operands near 2^53
  const half = b >> 1n;
  return a >= 0n ? (a + half) / b : -((-a + half) / b);
}

export function keySlope(prev: number, value: number, next: number, lagBefore: number, lagAfter: number): number {
  // 8.4.2 Slope at an interior key (seed eqs. 8-7, 8-8): the derivative at the middle key of
  // the parabola through three keys, RoundDiv((d1 r2^2 + d2 r1^2) << 8, r1 r2 (r1 + r2))
  const d1 = value - prev;
  const d2 = next - value;
  const r1 = lagBefore;
  const r2 = lagAfter;
  const num = (d1 * r2 * r2 + d2 * r1 * r1) * SLOPE_ONE;  // |num| < 2^53: exact
  const den = r1 * r2 * (r1 + r2);
  if (Math.abs(num) < EXACT) return RoundDiv(num, den);
  return Number(roundDivBig(BigInt(num), BigInt(den)));
}

export function endSlope(a: number, b: number, lag: number): number {
  // 8.4.3 Slope at the first and the last key: the one-sided difference
  return RoundDiv((b - a) * SLOPE_ONE, lag);
}

/** The Hermite basis at frame offsets k = 1 .. lag: [h01, h10, h11] per k. */
function hermiteBasis(lag: number): Float64Array {
  // 8.4.4 t = (k << 20) // lag, t2 = Round2(t t, 20), t3 = Round2(t2 t, 20) and the basis
  const out = new Float64Array(3 * lag);
  for (let k = 1; k <= lag; k++) {
    const t = Math.floor((k * T_ONE) / lag);
    const t2 = Math.floor((t * t + T_ONE / 2) / T_ONE);
    const t3 = Math.floor((t2 * t + T_ONE / 2) / T_ONE);
    out[3 * (k - 1)] = 3 * t2 - 2 * t3;
    out[3 * (k - 1) + 1] = t3 - 2 * t2 + t;
    out[3 * (k - 1) + 2] = t3 - t2;
  }
  return out;
}

function hermiteBig(v0: number, d: number, tan0: number, tan1: number, h01: number, h10: number, h11: number): number {
  // 8.4.4 The Hermite sample in BigInt, for sums that may exceed 2^53
  const sum = BigInt(h01) * BigInt(d) + BigInt(h10) * BigInt(tan0) + BigInt(h11) * BigInt(tan1);
  const value = BigInt(v0) + ((sum + BigInt(SUM_HALF)) >> BigInt(SUM_SHIFT));
  return Clip3(SAMPLE_MIN, SAMPLE_MAX, Number(value));
}

/** 8.4.4 Frames 1 .. lag from keys v0 to v1 with slopes s0, s1; frame k goes to
 * out[base + (k - 1) K ..], K = v0.length. */
export function hermiteSegment(v0: Int32Array, v1: Int32Array, s0: Float64Array, s1: Float64Array,
                               lag: number, out: Int32Array, base: number): void {
  // 8.4.4 Hermite segment reconstruction (seed eqs. 8-5, 8-6):
  // w = v0 + Round2(h01 (v1 - v0) 2^8 + h10 S0 r + h11 S1 r, 28), clipped
  const basis = hermiteBasis(lag);
  const K = v0.length;
  for (let j = 0; j < K; j++) {
    const a = v0[j];
    const d = (v1[j] - a) * SLOPE_ONE;     // < 2^32
    const tan0 = s0[j] * lag;              // < 2^42
    const tan1 = s1[j] * lag;
    // |h01| <= 3 x 2^20, |h10|, |h11| <= 2^20: the sum is below 2^20 (3|d| + |tan0| + |tan1|)
    const exact = 3 * Math.abs(d) + Math.abs(tan0) + Math.abs(tan1) < 2 ** 32;
    for (let k = 0; k < lag; k++) {
      const h01 = basis[3 * k], h10 = basis[3 * k + 1], h11 = basis[3 * k + 2];
      let value: number;
      if (exact) {
        value = a + Math.floor((h01 * d + h10 * tan0 + h11 * tan1 + SUM_HALF) / SUM_ONE);
        value = value < SAMPLE_MIN ? SAMPLE_MIN : value > SAMPLE_MAX ? SAMPLE_MAX : value;
      } else {
        value = hermiteBig(a, d, tan0, tan1, h01, h10, h11);
      }
      out[base + k * K + j] = value;
    }
  }
}
