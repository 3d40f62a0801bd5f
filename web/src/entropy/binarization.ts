// 9.7 Binarization: tree(n), uvlc and svlc.

import { newContexts, type Context } from "./context.js";
import type { RangeDecoder } from "./range_decoder.js";

export const TREE_MAX_BITS = 16;
export const UVLC_MAX_PREFIX = 24;

export function newTreeContexts(nbits: number): Context[] {
  // 9.7 tree(n): one context per node of the binary tree (index 0 unused)
  if (nbits < 0 || nbits > TREE_MAX_BITS) throw new RangeError(`tree symbol width ${nbits} is outside 0..16`);
  return newContexts(1 << nbits);
}

export class UvlcModel {
  // 9.7 uvlc contexts prefix[0..23] and suffix[k][i], in their initial state;
  // suffix rows are made when a prefix length first needs them
  readonly prefix = newContexts(UVLC_MAX_PREFIX);
  readonly suffix: (Context[] | undefined)[] = new Array(UVLC_MAX_PREFIX);
}

export function decodeTree(dec: RangeDecoder, ctxs: Context[], nbits: number): number {
  // 9.7 tree(n): n bits, most significant first, bit b with context m, m becomes 2m + b
  let m = 1;
  for (let i = 0; i < nbits; i++) m = 2 * m + dec.decodeBit(ctxs[m]);
  return m - (1 << nbits);
}

export function decodeBits(dec: RangeDecoder, nbits: number): number {
  // 9.7 bits(n): n bypass bits, most significant first
  let value = 0;
  for (let i = 0; i < nbits; i++) value = 2 * value + dec.decodeBypass();
  return value;
}

export function decodeUvlc(dec: RangeDecoder, model: UvlcModel): number {
  // 9.7 uvlc: a run of k one bits ended by a zero (24 ones is a range error), then k suffix bits
  let k = 0;
  while (dec.decodeBit(model.prefix[k]) === 1) {
    k++;
    if (k === UVLC_MAX_PREFIX) throw dec.error("range", `uvlc prefix too long: ${UVLC_MAX_PREFIX} one bits`);
  }
  if (k === 0) return 0;
  const row = (model.suffix[k] ??= newContexts(k));
  let s = 0;
  for (let i = 0; i < k; i++) s = 2 * s + dec.decodeBit(row[i]);
  return (1 << k) - 1 + s;
}

export function decodeSvlc(dec: RangeDecoder, model: UvlcModel): number {
  // 9.7 svlc: a uvlc magnitude with its own contexts, then, when non-zero, a bypass sign bit (1 = negative)
  const m = decodeUvlc(dec, model);
  if (m === 0) return 0;
  return dec.decodeBypass() ? -m : m;
}

export function decodeNonzeroSvlc(dec: RangeDecoder, model: UvlcModel): number {
  // 9.7 nonzero svlc: a value that cannot be 0, its magnitude minus one as a uvlc, then the bypass sign
  const m = decodeUvlc(dec, model) + 1;
  return dec.decodeBypass() ? -m : m;
}

