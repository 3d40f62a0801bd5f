// 8.6 Hybrid mode: the inverse DCT (8.6.2) and the hybrid segment (8.6.3).

import { BASIS_BITS, DCT_BASIS } from "../tables/constant_tables.js";
import { SAMPLE_MAX, SAMPLE_MIN } from "../levels.js";
import { windowWeight } from "./window.js";

const BASIS_ONE = 2 ** BASIS_BITS;

export function inverseDct(coeffs: ArrayLike<number>, size: number, out: Float64Array): void {
  // 8.6.2 Inverse DCT of Min(K, N) coefficients with the basis of B.2; |acc| <= 2^47
  const basis = DCT_BASIS[size];
  for (let i = 0; i < size; i++) {
    let acc = 0;
    for (let k = 0; k < coeffs.length; k++) acc += coeffs[k] * basis[k][i];
    out[i] = Math.floor((acc + BASIS_ONE / 2) / BASIS_ONE);
  }
}

/** 8.6.3 Frames 1 .. lag of a hybrid segment; coeffs[j] are DOF j's dequantised
 * coefficients; frame k goes to out[base + (k - 1) K ..]. */
export function hybridSegment(prev: Int32Array, coeffs: Float64Array[], lag: number, blendLength: number,
                              out: Int32Array, base: number): void {
  // 8.6.3 Hybrid segment: prev + res[k] + Round2(-res[0] W_B(k), 15) for k < blend_length, clipped
  const residual = new Float64Array(lag + 1);
  const weights = new Float64Array(lag + 1);
  for (let k = 1; k <= lag && k < blendLength; k++) weights[k] = windowWeight(k, blendLength);
  const K = prev.length;
  for (let j = 0; j < K; j++) {
    inverseDct(coeffs[j], lag + 1, residual);
    const offset = -residual[0];
    for (let k = 1; k <= lag; k++) {
      let value = prev[j] + residual[k];
      if (k < blendLength) value += Math.floor((offset * weights[k] + 16384) / 32768);  // |.| < 2^49
      out[base + (k - 1) * K + j] = value < SAMPLE_MIN ? SAMPLE_MIN : value > SAMPLE_MAX ? SAMPLE_MAX : value;
    }
  }
}
