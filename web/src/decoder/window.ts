// 8.5.1 Raised-cosine window weight and 8.5.2 window mixing.

import { RCOS, WINDOW_BITS, WINDOW_STEPS } from "../tables/constant_tables.js";

const ONE = 2 ** WINDOW_BITS;

export function windowWeight(k: number, length: number): number {
  // 8.5.1 W(k, L), 0 <= k <= L, L >= 1: RCOS linearly interpolated at x = (k << 16) // L
  const x = Math.floor((k * 65536) / length);  // 0 .. 65536
  const i = x >> 8;
  const f = x & 255;
  if (i >= WINDOW_STEPS) return RCOS[WINDOW_STEPS];
  return RCOS[i] + (((RCOS[i + 1] - RCOS[i]) * f + 128) >> 8);  // |.| < 2^24: 32-bit shift is exact
}

export function mix(a: number, b: number, weight: number): number {
  // 8.5.2 Window mixing: b + Round2((a - b) w, 15); |(a - b) w| < 2^39
  return b + Math.floor(((a - b) * weight + ONE / 2) / ONE);
}
