// 9.8 Segment data: the arithmetic-coded payload of a segment_data unit.

import { CeilLog2 } from "../conventions.js";
import { MODE_GESTURE, MODE_HYBRID, MODE_POSTURE, MODE_TRANSFORM, SAMPLE_MAX, SAMPLE_MIN } from "../levels.js";
import { decodeSvlc, decodeTree, newTreeContexts, UvlcModel } from "../entropy/binarization.js";
import { Context } from "../entropy/context.js";
import type { RangeDecoder } from "../entropy/range_decoder.js";
import type { GroupInfo } from "./sequence.js";
import { decodeInitialValues, decodeTransformSegment, type TransformState } from "./transform.js";

// 9.8 Segment kinds
export const KIND_POSTURE = 0;
export const KIND_GESTURE = 1;
export const KIND_FALLBACK = 2;
export const KIND_HYBRID = 3;
export const KIND_TRANSFORM = 4;

const MAX_COEFF_MAGNITUDE = 2 ** 30; // 9.8.4

export interface Segment {
  kind: number;
  lag: number;
  index: number;              // table entry (posture, gesture, fallback)
  coeffs: Float64Array[];     // dequantised coefficients per DOF (hybrid, transform)
  distance: number;           // transform: the long-term prediction's distance T (0: none)
  entry?: number;             // transform: the dictionary entry it predicts from (8.8.5), if any
  offset?: number;            // ... and the entry's frame the prediction starts from
}

export interface SegmentPayload {
  initialIndex: number | null;        // posture entry of the initial sample (posture, gesture)
  initialValues: Int32Array | null;   // the initial sample (hybrid, transform)
  segments: Segment[];
}

class Models {
  // 9.8.1 The contexts of one segment_data unit, in their initial state
  readonly postureBits: number;
  readonly gestureBits: number;
  readonly lag: Context[];
  readonly postureIndex: Context[];
  readonly gestureIndex: Context[];
  readonly kind = new Context();
  readonly initial = new UvlcModel();
  readonly coeff: UvlcModel[];

  constructor(group: GroupInfo, postureEntries: number, gestureEntries: number) {
    this.postureBits = CeilLog2(postureEntries);
    this.gestureBits = CeilLog2(gestureEntries);
    this.lag = newTreeContexts(group.lagBits);
    this.postureIndex = newTreeContexts(this.postureBits);
    this.gestureIndex = newTreeContexts(this.gestureBits);
    this.coeff = Array.from({ length: group.numCoeffs }, () => new UvlcModel());
  }
}

export function decodeSegmentPayload(dec: RangeDecoder, group: GroupInfo, numSegments: number, hasInitial: boolean,
                                     postureEntries: number, gestureEntries: number, framesLeft: number,
                                     transform: TransformState | null = null): SegmentPayload {
  // 9.8.2 Segment data: the initial sample at a random access point, then num_segments
  // segments; after each, the lags so far shall not run past the last frame. A transform
  // group's contexts are `transform`, kept by the group across units (9.9.1)
  const models = new Models(group, postureEntries, gestureEntries);
  const out: SegmentPayload = { initialIndex: null, initialValues: null, segments: [] };
  if (hasInitial) {
    if (group.mode === MODE_TRANSFORM) {
      out.initialValues = decodeInitialValues(dec, transform!, group.qps, group.defaults, group.dofKinds);
    } else if (group.mode === MODE_HYBRID) {
      out.initialValues = new Int32Array(group.dofs.length);
      for (let j = 0; j < group.dofs.length; j++) out.initialValues[j] = initialValue(dec, models);
    } else {
      out.initialIndex = entryIndex(dec, models.postureIndex, models.postureBits, postureEntries, "initial_posture_index");
    }
  }
  for (let s = 0; s < numSegments; s++) {
    const segment = decodeSegment(dec, group, models, postureEntries, gestureEntries, s, transform);
    framesLeft -= segment.lag;
    if (framesLeft < 0) throw dec.error("range", `segment ${s} runs past the last frame`);
    out.segments.push(segment);
  }
  return out;
}

function decodeSegment(dec: RangeDecoder, group: GroupInfo, models: Models, postureEntries: number,
                       gestureEntries: number, s: number, transform: TransformState | null): Segment {
  // 9.8.3 One segment: its lag, then what fills it by the group's mode
  const lag = decodeTree(dec, models.lag, group.lagBits) + 1;
  if (group.mode === MODE_POSTURE) {
    const index = entryIndex(dec, models.postureIndex, models.postureBits, postureEntries, `segment[${s}].posture_index`);
    return { kind: KIND_POSTURE, lag, index, coeffs: [], distance: 0 };
  }
  if (group.mode === MODE_GESTURE) {
    if (dec.decodeBit(models.kind)) {
      const index = entryIndex(dec, models.postureIndex, models.postureBits, postureEntries, `segment[${s}].posture_index`);
      return { kind: KIND_FALLBACK, lag, index, coeffs: [], distance: 0 };
    }
    const index = entryIndex(dec, models.gestureIndex, models.gestureBits, gestureEntries, `segment[${s}].gesture_index`);
    return { kind: KIND_GESTURE, lag, index, coeffs: [], distance: 0 };
  }
  if (group.mode === MODE_TRANSFORM) {
    const { distance, entry, offset, coeffs } = decodeTransformSegment(dec, transform!, group.qps, lag, group.dictionary);
    return { kind: KIND_TRANSFORM, lag, index: 0, coeffs, distance, entry, offset };
  }
  return { kind: KIND_HYBRID, lag, index: 0, coeffs: hybridCoeffs(dec, group, models, lag), distance: 0 };
}

function hybridCoeffs(dec: RangeDecoder, group: GroupInfo, models: Models, lag: number): Float64Array[] {
  // 9.8.4 Hybrid coefficients: Min(num_coeffs, lag + 1) per DOF, coefficient k with model
  // coeff[k], dequantised by the step of the DOF's kind; |q x step| <= 2^30
  const count = Math.min(group.numCoeffs, lag + 1);
  const out: Float64Array[] = [];
  for (let j = 0; j < group.dofs.length; j++) {
    const row = new Float64Array(count);
    for (let k = 0; k < count; k++) {
      const q = decodeSvlc(dec, models.coeff[k]);
      const step = group.coeffSteps[k][group.dofKinds[j]];
      const value = q * step;  // < 2^44
      if (value > MAX_COEFF_MAGNITUDE || value < -MAX_COEFF_MAGNITUDE) {
        throw dec.error("range", `coefficient ${q} x step ${step} exceeds 2^30`);
      }
      row[k] = value;
    }
    out.push(row);
  }
  return out;
}

function initialValue(dec: RangeDecoder, models: Models): number {
  // 9.8.2 initial_value[j] of a hybrid group, in the sample range
  const value = decodeSvlc(dec, models.initial);
  if (value < SAMPLE_MIN || value > SAMPLE_MAX) throw dec.error("range", `initial value ${value} outside the sample range`);
  return value;
}

function entryIndex(dec: RangeDecoder, ctxs: Context[], nbits: number, numEntries: number, name: string): number {
  // 9.8.5 Table entry index: tree(CeilLog2(M)), shall be below M (8.1.5 has checked M >= 1)
  const index = decodeTree(dec, ctxs, nbits);
  if (index >= numEntries) throw dec.error("range", `${name} ${index} is not below the table size ${numEntries}`);
  return index;
}
