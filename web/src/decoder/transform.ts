// 8.8 Transform mode and 9.9 its coefficients. A transform segment of lag r codes
// the r frames after the group's last known sample: each DOF is that sample plus an
// N-point inverse DST-VII (N the smallest of 4, 8, 16, 32 not below r) of its
// dequantised coefficients; a DOF's last level is never 0 and is a nonzero svlc with
// contexts of its own. The contexts and each DOF's previous levels persist
// from segment to segment and unit to unit of the group, and start again at a
// random access point (8.1.5). A segment may name a distance T (8.8.4, 9.9.4): each
// DOF then follows the motion it made T frames earlier, from its last sample, and the
// coefficients code what differs; T never reaches past the random access point.
// Where it does not, a segment may follow a stretch of the layout's dictionary instead
// (8.8.5, 9.9.5): entry m from its frame t on, copied from the last sample the same way.
//
// Integers: |level x QStep| <= 2^33 and |basis| < 2^14, so the sum of at most 32
// products stays below 2^52: exact in doubles. Round2 divides by a power of two
// and floors (conventions.ts), the arithmetic shift of the exact integer.

import { CeilLog2, Clip3, Round2 } from "../conventions.js";
import { decodeBits, decodeNonzeroSvlc, decodeSvlc, decodeUvlc, UvlcModel } from "../entropy/binarization.js";
import { Context, newContexts } from "../entropy/context.js";
import type { RangeDecoder } from "../entropy/range_decoder.js";
import { SAMPLE_MAX, SAMPLE_MIN } from "../levels.js";
import type { GestureTable } from "./tables.js";
import { BASIS_BITS, PREFIX_INIT, SUFFIX_INIT, TRANSFORM_BASIS } from "../tables/constant_tables.js";

export const QSTEP_BITS = 3;              // 8.8.1: quantiser steps in units of 2^-3 sample
export const MAX_QP = 127;
export const MAX_SCALED_COEFF = 2 ** 33;  // 9.9.3: |level x QStep(qp)| shall not exceed 2^33
export const COUNT_CLASSES = 7;           // 9.9.1: coeff_count contexts, by the previous count (5, 6 below)
export const COUNT_NO_PREVIOUS = 5;       // 9.9.1: ... of a DOF with no previous segment
export const COUNT_STILL = 6;             // 9.9.1: ... of a DOF whose every segment since the random access point had count 0
export const LEVEL_CLASSES = 10;          // 9.9.1: coeff_level contexts, by coefficient index
export const MAGNITUDE_CLASSES = 4;       // 9.9.1: ... and by the same coefficient of the previous segment (3: none)
export const INITIAL_CLASSES = 2;         // 9.9.1: initial_level contexts, by dof_kind (rotation, translation)
export const MAX_LTP_DISTANCE = 256;      // 8.8.4: the farthest back a long-term prediction reaches, in frames
export const INITIAL_LTP_DISTANCE = 32;   // 9.9.4: the distance a random access point predicts the first one from
export const LTP_FLAG_CONTEXTS = 2;       // 9.9.1: ltp_flag contexts, by the group's previous ltp_flag
export const DICT_FLAG_CONTEXTS = 2;      // 9.9.1: dict_flag contexts, by the group's previous dict_flag

export function TransformSize(lag: number): number {
  // 8.8.2 Transform size: the smallest of 4, 8, 16, 32 that holds lag frames
  let n = 4;
  while (n < lag) n *= 2;
  return n;
}

export function QStep(qp: number): number {
  // 8.8.1 Quantiser step of qp in units of 2^-3 sample: (8 + qp % 8) x 2^(qp / 8)
  return (8 + (qp & 7)) * 2 ** (qp >> 3);
}

export function dofQp(baseQp: number, qpOffset: number): number {
  // 8.8.1 A DOF's qp: the group's base_qp moved by the DOF's DofQpOffset (7.3.2)
  return Clip3(0, MAX_QP, baseQp + qpOffset);
}

export function CountClass(count: number): number {
  // 9.9.1 Context class of coeff_count from the DOF's previous count
  if (count <= 1) return count;
  if (count <= 3) return 2;
  if (count <= 7) return 3;
  return 4;
}

export function CountContext(prev: number[] | null, moved: boolean): number {
  // 9.9.1 Context of coeff_count: class 5 after a random access point, 6 while every segment
  // since it had count 0 (moved: a level coded since), else the previous count's class
  if (prev === null) return COUNT_NO_PREVIOUS;
  if (!moved) return COUNT_STILL;
  return CountClass(prev.length);
}

export function MagnitudeClass(prev: number[] | null, k: number): number {
  // 9.9.1 Context of coefficient k by the previous segment: 3 after a random access point, else Min(|level|, 2)
  if (prev === null) return MAGNITUDE_CLASSES - 1;
  return k < prev.length ? Math.min(Math.abs(prev[k]), 2) : 0;
}

export function LevelClass(k: number): number {
  // 9.9.1 Context class of coefficient k: 0..3 alone, then two classes per octave
  if (k < 4) return k;
  const b = 31 - Math.clz32(k);
  return 4 + 2 * (b - 2) + ((k >> (b - 1)) & 1);
}

export class TransformState {
  // 9.9.1 The contexts of a transform group and each DOF's previous levels, in the
  // state of a random access point: trained contexts (Table B.4), no previous coefficients
  readonly count: UvlcModel[] = Array.from({ length: COUNT_CLASSES }, () => new UvlcModel());
  readonly level: UvlcModel[][] = Array.from({ length: LEVEL_CLASSES },
    () => Array.from({ length: MAGNITUDE_CLASSES }, () => new UvlcModel()));
  readonly initial: UvlcModel[] = Array.from({ length: INITIAL_CLASSES }, () => new UvlcModel());
  readonly last: UvlcModel[][] = Array.from({ length: LEVEL_CLASSES },
    () => Array.from({ length: MAGNITUDE_CLASSES }, () => new UvlcModel()));
  readonly prevLevels: (number[] | null)[];
  readonly moved: boolean[];   // a level coded since the random access point, per DOF
  // 9.9.4 Long-term prediction: fresh contexts, no frames to reach back to
  readonly ltpFlag: Context[] = newContexts(LTP_FLAG_CONTEXTS);
  readonly ltpDistance = new UvlcModel();
  prevLtpFlag = 0;
  prevDistance = INITIAL_LTP_DISTANCE;
  available = 0;   // frames coded since the random access point, at most MAX_LTP_DISTANCE
  // 9.9.5 Dictionary prediction: fresh contexts
  readonly dictFlag: Context[] = newContexts(DICT_FLAG_CONTEXTS);
  prevDictFlag = 0;

  constructor(numDofs: number) {
    this.prevLevels = new Array(numDofs).fill(null);
    this.moved = new Array(numDofs).fill(false);
    initialiseContexts(transformModels(this));
  }
}

export class History {
  // 8.8.4 The last MaxLtpDistance + 1 samples of a transform group since its random access
  // point, frame-major; room for twice that, so that a full buffer moves once per that many frames
  private readonly buf: Int32Array;
  private start = 0;
  private frames = 0;

  constructor(private readonly K: number) {
    this.buf = new Int32Array(2 * (MAX_LTP_DISTANCE + 1) * K);
  }

  clear(): void {
    this.start = 0;
    this.frames = 0;
  }

  push(src: Int32Array, offset: number, n: number): void {
    const K = this.K, capacity = this.buf.length / K;
    for (let i = 0; i < n; i++) {
      if (this.start + this.frames === capacity) {
        this.buf.copyWithin(0, this.start * K, (this.start + this.frames) * K);
        this.start = 0;
      }
      this.buf.set(src.subarray(offset + i * K, offset + (i + 1) * K), (this.start + this.frames) * K);
      if (this.frames === MAX_LTP_DISTANCE + 1) this.start++;
      else this.frames++;
    }
  }

  /** Sample j of the frame `back` frames before the last one (0: the last). */
  at(back: number, j: number): number {
    return this.buf[(this.start + this.frames - 1 - back) * this.K + j];
  }
}

function transformModels(state: TransformState): UvlcModel[] {
  // 9.9.1 The uvlc models of a transform group, numbered as in Table B.4
  return [...state.count, ...state.level.flat(), ...state.initial, ...state.last.flat()];
}

function initialiseContexts(models: UvlcModel[]): void {
  // 9.9.1 Trained initial states: each context Table B.4 lists starts with its p and n
  for (let r = 0; r < PREFIX_INIT.length; r += 4) {
    const ctx = models[PREFIX_INIT[r]].prefix[PREFIX_INIT[r + 1]];
    ctx.p = PREFIX_INIT[r + 2];
    ctx.n = PREFIX_INIT[r + 3];
  }
  for (let r = 0; r < SUFFIX_INIT.length; r += 5) {
    const model = models[SUFFIX_INIT[r]];
    const k = SUFFIX_INIT[r + 1];
    const ctx = (model.suffix[k] ??= newContexts(k))[SUFFIX_INIT[r + 2]];
    ctx.p = SUFFIX_INIT[r + 3];
    ctx.n = SUFFIX_INIT[r + 4];
  }
}

function dequantise(dec: RangeDecoder, level: number, qp: number): number {
  // 9.9.3 A coefficient level times its DOF's step, within 2^33 (the product < 2^44)
  const value = level * QStep(qp);
  if (value > MAX_SCALED_COEFF || value < -MAX_SCALED_COEFF) {
    throw dec.error("range", `coefficient level ${level} at qp ${qp} exceeds 2^33`);
  }
  return value;
}

export function decodeInitialValues(dec: RangeDecoder, state: TransformState, qps: number[], defaults: number[],
                                    kinds: number[]): Int32Array {
  // 9.9.2 Initial sample of a transform group: each DOF's default plus a quantised offset,
  // its level coded with the initial model of its dof_kind
  const out = new Int32Array(qps.length);
  for (let j = 0; j < qps.length; j++) {
    const level = decodeSvlc(dec, state.initial[kinds[j]]);
    const offset = Round2(dequantise(dec, level, qps[j]), QSTEP_BITS);
    out[j] = Clip3(SAMPLE_MIN, SAMPLE_MAX, defaults[j] + offset);
  }
  return out;
}

export function decodeTransformSegment(dec: RangeDecoder, state: TransformState, qps: number[], lag: number,
                                       dictionary: GestureTable | null = null):
    { distance: number; entry: number; offset: number; coeffs: Float64Array[] } {
  // 9.9.3 A transform segment: its prediction (9.9.4, 9.9.5), then its coefficients
  const distance = decodeLtp(dec, state, lag);
  const [entry, offset] = distance ? [-1, 0] : decodeDictionary(dec, state, dictionary, lag);
  const coeffs = decodeTransformCoeffs(dec, state, qps, lag);
  state.available = Math.min(state.available + lag, MAX_LTP_DISTANCE);
  return { distance, entry, offset, coeffs };
}

function decodeDictionary(dec: RangeDecoder, state: TransformState, dictionary: GestureTable | null,
                          lag: number): [number, number] {
  // 9.9.5 Dictionary prediction: where an entry of the layout's dictionary holds more than lag
  // frames, a flag; when set, the entry and the frame of it the prediction starts from
  if (dictionary === null || dictionary.length <= lag) return [-1, 0];
  const flag = dec.decodeBit(state.dictFlag[state.prevDictFlag]);
  state.prevDictFlag = flag;
  if (!flag) return [-1, 0];
  const entries = dictionary.entries.length;
  const entry = decodeBits(dec, CeilLog2(entries));
  if (entry >= entries) throw dec.error("range", `dict_entry ${entry} but the dictionary has ${entries} entries`);
  const offset = decodeBits(dec, CeilLog2(dictionary.length - lag));
  if (offset > dictionary.length - lag - 1) {
    throw dec.error("range", `dict_offset ${offset} leaves fewer than ${lag} frames of the ${dictionary.length}-frame entry after it`);
  }
  return [entry, offset];
}

function decodeLtp(dec: RangeDecoder, state: TransformState, lag: number): number {
  // 9.9.4 Long-term prediction: where the group has coded lag frames since its random access
  // point, a flag; when set, the distance as a difference from the group's previous distance
  if (state.available < lag) return 0;
  const flag = dec.decodeBit(state.ltpFlag[state.prevLtpFlag]);
  state.prevLtpFlag = flag;
  if (!flag) return 0;
  const distance = state.prevDistance + decodeSvlc(dec, state.ltpDistance);
  if (distance < lag || distance > state.available) {
    throw dec.error("range", `long-term prediction distance ${distance} outside ${lag}..${state.available}`);
  }
  state.prevDistance = distance;
  return distance;
}

export function decodeTransformCoeffs(dec: RangeDecoder, state: TransformState, qps: number[], lag: number): Float64Array[] {
  // 9.9.3 Transform coefficients: per DOF a count (at most the transform size), then
  // that many levels, each dequantised by the DOF's step
  const size = TransformSize(lag);
  const out: Float64Array[] = [];
  for (let j = 0; j < qps.length; j++) {
    const prev = state.prevLevels[j];
    const count = decodeUvlc(dec, state.count[CountContext(prev, state.moved[j])]);
    if (count > size) throw dec.error("range", `coeff_count ${count} exceeds the transform size ${size}`);
    state.moved[j] = state.moved[j] || count > 0;
    const levels: number[] = new Array(count);
    const row = new Float64Array(count);
    for (let k = 0; k < count; k++) {
      const l = LevelClass(k), m = MagnitudeClass(prev, k);
      // the count ends at the last non-zero level
      levels[k] = k < count - 1 ? decodeSvlc(dec, state.level[l][m]) : decodeNonzeroSvlc(dec, state.last[l][m]);
    }
    state.prevLevels[j] = levels;
    for (let k = 0; k < count; k++) row[k] = dequantise(dec, levels[k], qps[j]);
    out.push(row);
  }
  return out;
}

export function transformSegment(prev: Int32Array, coeffs: Float64Array[], lag: number, out: Int32Array, base: number,
                                 history: History | null = null, distance = 0, dictionary: GestureTable | null = null,
                                 entry = -1, offset = 0): void {
  // 8.8.3 Transform segment: for every DOF j and frame i < lag, the last sample plus the
  // prediction - long-term, P_i = h[f - T + 1 + i] - h[f - T] (8.8.4), or from the dictionary,
  // P_i = E[m][offset + 1 + i] - E[m][offset] (8.8.5), else 0 - plus
  // Round2(sum_k coeff[k] x basis[k][i], BASIS_BITS + QSTEP_BITS); out is frame-major from base
  const basis = TRANSFORM_BASIS[TransformSize(lag)];
  const K = prev.length;
  const shift = BASIS_BITS + QSTEP_BITS;
  for (let j = 0; j < K; j++) {
    const c = coeffs[j];
    const column = entry >= 0 ? dictionary!.entries[entry][j] : null;
    const from = distance > 0 ? history!.at(distance, j) : column !== null ? column[offset] : 0;
    for (let i = 0; i < lag; i++) {
      let acc = 0;
      for (let k = 0; k < c.length; k++) acc += c[k] * basis[k][i];
      const pred = distance > 0 ? history!.at(distance - 1 - i, j) - from
        : column !== null ? column[offset + 1 + i] - from : 0;
      out[base + i * K + j] = Clip3(SAMPLE_MIN, SAMPLE_MAX, prev[j] + pred + Round2(acc, shift));
    }
  }
}
