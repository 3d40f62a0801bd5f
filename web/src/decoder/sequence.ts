// 7.3 Sequence header semantics: the checks the syntax table cannot express,
// and the per-group facts the decoding process uses.

import { BitstreamError, type ErrorClass } from "../errors.js";
import { LEVELS, MODE_HYBRID, MODE_TRANSFORM, PROFILES, SAMPLE_MAX, SAMPLE_MIN, type Level } from "../levels.js";
import { Clip3 } from "../conventions.js";
import type { JointSyntax, SequenceHeaderSyntax } from "../syntax/sequence_header.js";
import type { Unit } from "../syntax/units.js";
import type { GestureTable } from "./tables.js";
import { dofQp } from "./transform.js";

export const MAX_HYBRID_LAG_BITS = 6;     // 7.3.3: a hybrid segment's transform size lag + 1 is at most 65
export const MAX_TRANSFORM_LAG_BITS = 5;  // 7.3.3: a transform segment's lag is at most 32
// 6.3.4 channel_type values (BVH channel names)
export const CHANNEL_TYPES = ["Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"] as const;

export interface GroupInfo {
  index: number;
  name: string;
  mode: number;
  dofs: number[];
  lagBits: number;
  blendLength: number;
  numCoeffs: number;
  coeffSteps: [number, number][]; // (rotation, translation) step per coefficient
  dofKinds: number[];             // dof_kind of each of the group's DOFs
  turns: number[];                // TurnSamples of each of the group's DOFs (7.3.2)
  qps: number[];                  // transform mode: each DOF's qp (8.8.1); empty otherwise
  defaults: number[];             // transform mode: each DOF's DofDefault (7.3.2); empty otherwise
  dictionary: GestureTable | null; // transform mode: the layout's dictionary on the group's DOFs (7.3.6)
}

export interface SequenceInfo {
  profile: number;
  level: Level;
  frameRateNum: number;
  frameRateDen: number;
  numFrames: number | null;
  lengthUnit: string;
  dofNames: string[];
  dofKinds: number[];
  dofSteps: [number, number][];   // (mantissa, exponent): step = mantissa x 10^exponent
  groups: GroupInfo[];
  header: SequenceHeaderSyntax;   // every parsed element, skeleton included
}

function fail(message: string, unit: Unit, element: string, cls: ErrorClass = "syntax"): BitstreamError {
  return new BitstreamError(cls, message, { byteOffset: unit.payloadOffset, unit: "sequence_header", element });
}

export function turnSamples(kind: number, mantissa: number, exponent: number): number {
  // 7.3.2 TurnSamples: the samples in 360 degrees of a rotation DOF whose step divides a
  // turn exactly (360 x 10^-exponent / mantissa); 0 for every other DOF. 360 x 10^12 < 2^53.
  if (kind !== 0 || exponent > 0) return 0;
  const degrees = 360 * 10 ** -exponent;
  if (degrees % mantissa !== 0) return 0;
  return degrees / mantissa;
}

export function dofSteps(h: SequenceHeaderSyntax): [number, number][] {
  // 7.3.2 Each DOF's step (mantissa, exponent): its own, or its kind's when the steps are uniform
  if (!h.dof_steps_uniform) return h.dof_step_mantissa.map((m, i) => [m, h.dof_step_exponent[i]]);
  const byKind = [h.rotation_step!, h.translation_step!];
  return h.dof_kind.map((k) => byKind[k]);
}

export function dofNames(h: SequenceHeaderSyntax): string[] {
  // 7.3.4 With a skeleton, DOF i is named joint_name.channel of the i-th channel in joint order
  if (!h.joints) return h.dof_name!;
  return h.joints.flatMap((j) => j.channel_type.map((c) => `${j.joint_name}.${CHANNEL_TYPES[c]}`));
}

function roundDivBig(a: bigint, b: bigint): bigint {
  // 4.6.2 RoundDiv on integers beyond 2^53 (an offset times a power of ten)
  return a >= 0n ? (a + b / 2n) / b : -((-a + b / 2n) / b);
}

export function restSamples(h: SequenceHeaderSyntax, steps: [number, number][]): number[] {
  // 7.3.2 RestSample[i]: for DOF i that is the Xposition, Yposition or Zposition channel
  // of a joint, that joint's offset along the axis in the DOF's steps, rounded to nearest
  // (offsets are in 10^offset_exponent length_unit, a step is mantissa x 10^exponent); 0 otherwise
  const rest = new Array<number>(h.dof_kind.length).fill(0);
  if (!h.joints) return rest;
  let i = 0;
  for (const joint of h.joints) {
    for (const channel of joint.channel_type) {
      if (channel < 3) {   // the position channels; their count is num_dofs (7.3.4)
        const [mantissa, exponent] = steps[i];
        const num = BigInt(joint.offset[channel]) * 10n ** BigInt(Math.max(0, h.offset_exponent - exponent));
        const den = BigInt(mantissa) * 10n ** BigInt(Math.max(0, exponent - h.offset_exponent));
        const r = roundDivBig(num, den);
        // a rest sample past the sample range is clipped with the sum below: keep it exact enough
        rest[i] = Number(r > 2n ** 40n ? 2n ** 40n : r < -(2n ** 40n) ? -(2n ** 40n) : r);
      }
      i++;
    }
  }
  return rest;
}

export function dofDefaults(h: SequenceHeaderSyntax, steps: [number, number][]): number[] {
  // 7.3.2 DofDefault[i] = Clip3(SampleMin, SampleMax, RestSample[i] + dof_default_delta[i])
  const rest = restSamples(h, steps);
  return h.dof_default_delta.map((d, i) => Clip3(SAMPLE_MIN, SAMPLE_MAX, rest[i] + d));
}

export function qpPredictors(h: SequenceHeaderSyntax): number[] {
  // 7.3.2 QpPredictor[i]: channel c of a joint spliced from a base joint with more than c
  // channels is predicted by the base's channel c; every other DOF by the previous DOF (-1)
  const predictors = new Array<number>(h.num_dofs).fill(-1);
  if (!h.joints) return predictors;
  const first: number[] = [];
  let i = 0;
  for (const joint of h.joints) {
    first.push(i);
    i += joint.channel_type.length;
  }
  h.joints.forEach((joint, n) => {
    if (!joint.name_base) return;
    const base = joint.name_base - 1;
    const count = Math.min(joint.channel_type.length, h.joints![base].channel_type.length);
    for (let c = 0; c < count; c++) predictors[first[n] + c] = first[base] + c;
  });
  return predictors;
}

export function dofQpOffsets(h: SequenceHeaderSyntax): number[] {
  // 7.3.2 DofQpOffset[i] = its predictor + dof_qp_delta[i]: DofQpOffset[QpPredictor[i]], or
  // the previous DOF's (0 before DOF 0)
  const predictors = qpPredictors(h);
  const offsets: number[] = [];
  h.dof_qp_delta.forEach((delta, i) => {
    const p = predictors[i];
    offsets.push((p >= 0 ? offsets[p] : i > 0 ? offsets[i - 1] : 0) + delta);
  });
  return offsets;
}

function groupInfo(g: number, h: SequenceHeaderSyntax, steps: [number, number][], qpOffsets: number[],
                   defaults: number[], owner: number[], unit: Unit): GroupInfo {
  // 7.3.3 One group: mode allowed by the profile, a hybrid group's lag_bits at most 6 and a
  // transform group's at most 5, no DOF in two groups (owner[d] is the group of DOF d)
  const gh = h.groups[g];
  if (!PROFILES[h.profile].modes.includes(gh.group_mode)) {
    throw fail(`group ${g} uses mode ${gh.group_mode}, not allowed in profile ${h.profile}`, unit, "group_mode", "profile");
  }
  if (gh.group_mode === MODE_HYBRID && gh.lag_bits > MAX_HYBRID_LAG_BITS) {
    throw fail(`hybrid group ${g} has lag_bits ${gh.lag_bits} > ${MAX_HYBRID_LAG_BITS}`, unit, "lag_bits", "level");
  }
  if (gh.group_mode === MODE_TRANSFORM && gh.lag_bits > MAX_TRANSFORM_LAG_BITS) {
    throw fail(`transform group ${g} has lag_bits ${gh.lag_bits} > ${MAX_TRANSFORM_LAG_BITS}`, unit, "lag_bits", "level");
  }
  for (const d of gh.group_dof) {
    if (owner[d] !== -1) throw fail(`DOF ${d} is in groups ${owner[d]} and ${g}`, unit, "group_dof", "range");
    owner[d] = g;
  }
  return {
    index: g, name: gh.group_name, mode: gh.group_mode, dofs: gh.group_dof, lagBits: gh.lag_bits,
    blendLength: gh.blend_length, numCoeffs: gh.num_coeffs,
    coeffSteps: gh.rotation_coeff_step.map((r, k) => [r, gh.translation_coeff_step[k]]),
    dofKinds: gh.group_dof.map((d) => h.dof_kind[d]),
    turns: gh.group_dof.map((d) => turnSamples(h.dof_kind[d], steps[d][0], steps[d][1])),
    qps: gh.group_mode === MODE_TRANSFORM ? gh.group_dof.map((d) => dofQp(gh.base_qp, qpOffsets[d])) : [],
    defaults: gh.group_mode === MODE_TRANSFORM ? gh.group_dof.map((d) => defaults[d]) : [],
    dictionary: null,   // set once the layout's dictionary is resolved (7.3.6, stream_decoder.ts)
  };
}

const OFFSET_MIN = -(2 ** 31);      // 6.3.4: the legal range of offset_x
const OFFSET_MAX = 2 ** 31 - 1;

function moved(value: [number, number, number], delta: [number, number, number], n: number, name: string,
               unit: Unit): [number, number, number] {
  return value.map((v, a) => {
    const sum = v + delta[a];
    const axis = "xyz"[a];
    if (sum < OFFSET_MIN || sum > OFFSET_MAX) {
      throw fail(`joint ${n}: ${name}_${axis} plus its delta is ${sum}, outside ${OFFSET_MIN}..${OFFSET_MAX}`,
                 unit, `${name}_delta_${axis}`, "range");
    }
    return sum;
  }) as [number, number, number];
}

function skeletonJoints(h: SequenceHeaderSyntax, unit: Unit): JointSyntax[] {
  // 7.3.5 The skeleton: the layout's joints, each offset and end site moved by its delta
  // when offset_deltas_present is 1; a moved value outside the range of offset_x is an error
  const deltas = h.offset_deltas;
  if (!deltas) return h.joints!;
  return h.joints!.map((j, n) => ({
    ...j, offset: moved(j.offset, deltas[n].offset, n, "offset", unit),
    end_site: j.end_site ? moved(j.end_site, deltas[n].end_site!, n, "end_site", unit) : null,
  }));
}

function skeletonDofKinds(h: SequenceHeaderSyntax, unit: Unit): number[] {
  // 7.3.4 With a skeleton, the channels in joint order are the DOFs in order, and each
  // DOF's dof_kind is its channel's (Table 5): the channel count must be num_dofs
  const kinds = h.joints!.flatMap((j) => j.channel_type.map((c) => (CHANNEL_TYPES[c].endsWith("rotation") ? 0 : 1)));
  if (kinds.length !== h.num_dofs) {
    throw fail(`the skeleton has ${kinds.length} channels for ${h.num_dofs} DOFs`, unit, "num_dofs");
  }
  return kinds;
}

function jointParent(out: JointSyntax[], n: number, up: number, unit: Unit): number {
  // 7.3.4 JointParent[n]: the joint joint_parent_up steps up the chain from joint n - 1
  // through its ancestors (0: joint n - 1 itself); one step past the chain's root, -1
  const chain: number[] = [];
  for (let j = n - 1; j >= 0; j = out[j].joint_parent) chain.push(j);
  if (up > chain.length) {
    throw fail(`joint ${n}: joint_parent_up = ${up} goes past the root of joint ${n - 1}'s chain ` +
               `(${chain.length} ancestors with itself)`, unit, "joint_parent_up", "range");
  }
  return up < chain.length ? chain[up] : -1;
}

const MAX_NAME_BYTES = 64;   // 4.10.4: the longest string

function namedJoints(joints: JointSyntax[], unit: Unit): JointSyntax[] {
  // 7.3.4 Each joint's name: its own joint_name, or the name of joint name_base - 1 with
  // splice_delete bytes at splice_start replaced by splice_insert; and its channels: its
  // own, or the previous joint's when channels_as_previous is 1
  const out: JointSyntax[] = [];
  joints.forEach((j, n) => {
    let joint_name = j.joint_name;
    if (j.name_base) {
      const base = new TextEncoder().encode(out[j.name_base - 1].joint_name);
      if (j.splice_start + j.splice_delete > base.length) {
        throw fail(`joint ${n}: splice_start + splice_delete = ${j.splice_start + j.splice_delete} exceeds the ` +
                   `${base.length} bytes of its base name`, unit, "splice_delete", "range");
      }
      const insert = new TextEncoder().encode(j.splice_insert);
      const name = new Uint8Array([...base.subarray(0, j.splice_start), ...insert,
                                   ...base.subarray(j.splice_start + j.splice_delete)]);
      if (name.length > MAX_NAME_BYTES) {
        throw fail(`joint ${n}: the spliced name has ${name.length} bytes, more than ${MAX_NAME_BYTES}`,
                   unit, "splice_insert", "range");
      }
      try {
        joint_name = new TextDecoder("utf-8", { fatal: true }).decode(name);
      } catch {
        throw fail(`joint ${n}: the spliced name is not valid UTF-8`, unit, "splice_insert");
      }
    }
    const channel_type = j.channels_as_previous ? [...out[n - 1].channel_type] : j.channel_type;  // from joint 1 on
    const joint_parent = jointParent(out, n, j.joint_parent_up, unit);
    const named = { ...j, joint_name, joint_parent, channel_type };
    if (j.offset_from_base) predictOffsets(named, out[j.name_base - 1], n, unit);
    out.push(named);
  });
  return out;
}

// 7.3.4 OffsetFromBase: the sign of each axis of the base joint's offset that predicts a
// joint's (none, the same, x mirrored, y mirrored, z mirrored)
const BASE_SIGNS: readonly (readonly number[])[] = [[], [1, 1, 1], [-1, 1, 1], [1, -1, 1], [1, 1, -1]];

function predictOffsets(joint: JointSyntax, base: JointSyntax, n: number, unit: Unit): void {
  // 7.3.4 A predicted joint's offset: the coded values plus the base joint's, each axis signed
  // by BASE_SIGNS[offset_from_base]; its end site likewise when both have one; the sums in range
  const signs = BASE_SIGNS[joint.offset_from_base];
  const predict = (value: [number, number, number], from: [number, number, number], name: string) =>
    value.map((v, a) => {
      const sum = v + signs[a] * from[a];
      if (sum < OFFSET_MIN || sum > OFFSET_MAX) {
        throw fail(`joint ${n}: ${name}_${"xyz"[a]} plus its prediction is ${sum}, outside ${OFFSET_MIN}..${OFFSET_MAX}`,
                   unit, `${name}_${"xyz"[a]}`, "range");
      }
      return sum;
    }) as [number, number, number];
  joint.offset = predict(joint.offset, base.offset, "offset");
  if (joint.end_site && base.end_site) joint.end_site = predict(joint.end_site, base.end_site, "end_site");
}

export function sequenceInfo(h: SequenceHeaderSyntax, unit: Unit): SequenceInfo {
  // 7.3 Sequence header semantics, checked in the order of 7.3.3: groups, DOF names,
  // a DOF in no group, then the skeleton
  if (h.joints) h = { ...h, joints: namedJoints(h.joints, unit) };
  if (h.joints) h = { ...h, dof_kind: skeletonDofKinds(h, unit) };
  const owner = new Array<number>(h.num_dofs).fill(-1);
  const steps = dofSteps(h);
  // the per-DOF values of 7.3.2, derived once for every group
  const qpOffsets = dofQpOffsets(h);
  const defaults = dofDefaults(h, steps);
  const groups = h.groups.map((_, g) => groupInfo(g, h, steps, qpOffsets, defaults, owner, unit));
  const names = dofNames(h);
  names.forEach((name, i) => {
    if (!name || name.includes("\n")) throw fail(`DOF ${i} has an empty name or one with a line feed`, unit, "dof_name");
  });
  const orphan = owner.indexOf(-1);
  if (orphan !== -1) throw fail(`DOF ${orphan} is in no group`, unit, "group_dof", "range");
  if (h.joints) h = { ...h, joints: skeletonJoints(h, unit) };
  return {
    profile: h.profile, level: LEVELS[h.level], frameRateNum: h.frame_rate_num, frameRateDen: h.frame_rate_den,
    numFrames: h.num_frames, lengthUnit: h.length_unit, dofNames: names, dofKinds: h.dof_kind,
    dofSteps: steps, groups, header: h,
  };
}
