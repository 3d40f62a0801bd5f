// Arithmetic conventions (clause 4.6) on JavaScript numbers.
//
// Every operand here is an integer below 2^53 in magnitude (Table 4.8 gives
// the widths; the one computation that can exceed 2^53, the Hermite sum of
// 8.4.4, and the slope division of 8.4.2 near its bound, go through
// bigint.ts). Shifts are written as multiplications and divisions by powers
// of two because JavaScript's << and >> work on 32 bits; dividing by a power
// of two is exact in binary floating point, so Math.floor of the quotient is
// the floor the spec means.

const POW2: number[] = Array.from({ length: 64 }, (_, n) => 2 ** n);

export function pow2(n: number): number {
  // 4.2 2^n, for the exponents the decoder uses (0 .. 63)
  return POW2[n];
}

export function Round2(x: number, n: number): number {
  // 4.6.1 Round2: x / 2^n rounded to nearest, halves toward +infinity
  if (n === 0) return x;
  return Math.floor((x + POW2[n - 1]) / POW2[n]);
}

export function RoundDiv(a: number, b: number): number {
  // 4.6.2 RoundDiv: a / b (b > 0) rounded to nearest, halves away from zero.
  // Exact for |a| + b < 2^53: then the floating quotient is never rounded up
  // to the next integer (callers with larger operands use bigint.ts).
  const half = Math.floor(b / 2);
  if (a >= 0) return Math.floor((a + half) / b);
  return -Math.floor((-a + half) / b);
}

export function Clip3(lo: number, hi: number, x: number): number {
  // 4.6.3 Clip3
  return x < lo ? lo : x > hi ? hi : x;
}

export function CeilLog2(x: number): number {
  // 4.6.4 CeilLog2: the number of bits needed to code the values 0 .. x - 1
  let n = 0;
  while (POW2[n] < x) n++;
  return n;
}

export function Mod(a: number, b: number): number {
  // 4.6.5 Mod: the remainder of a / b (b > 0) in 0 .. b - 1, also for negative a
  const r = a % b;
  return r < 0 ? r + b : r;
}

export function WrapDiff(d: number, turn: number): number {
  // 4.6.6 WrapDiff: d reduced modulo a turn into -(turn >> 1) .. turn - (turn >> 1) - 1;
  // turn = 0 (a DOF that does not wrap) leaves d unchanged
  if (turn === 0) return d;
  const half = Math.floor(turn / 2);
  return Mod(d + half, turn) - half;
}
