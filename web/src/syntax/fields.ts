// 8.1 Parsing a payload: after each syntax element the decoder checks its legal
// range and reports the class the element's semantics name ("range" where they
// name none). These helpers read one element of a clause 6 syntax table with
// its legal range.

import type { ErrorClass } from "../errors.js";
import type { BitReader } from "./bits.js";

function check(r: BitReader, name: string, value: number, lo: number, hi: number, cls: ErrorClass, start: number): number {
  // 8.1 A syntax element outside its legal range is an error of its class
  if (value < lo || value > hi) throw r.error(`${name} = ${value} is outside ${lo}..${hi}`, name, cls, start);
  return value;
}

/** u(n), in lo..hi when a range is given. */
export function u(r: BitReader, n: number, name: string, lo = -Infinity, hi = Infinity, cls: ErrorClass = "range"): number {
  const start = r.pos;
  return check(r, name, r.u(n, name), lo, hi, cls, start);
}

/** ue(v), in lo..hi when a range is given. */
export function ue(r: BitReader, name: string, lo = -Infinity, hi = Infinity, cls: ErrorClass = "range"): number {
  const start = r.pos;
  return check(r, name, r.ue(name), lo, hi, cls, start);
}

/** se(v), in lo..hi when a range is given. */
export function se(r: BitReader, name: string, lo = -Infinity, hi = Infinity, cls: ErrorClass = "range"): number {
  const start = r.pos;
  return check(r, name, r.se(name), lo, hi, cls, start);
}
