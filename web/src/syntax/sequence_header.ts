// 6.3 Sequence header syntax, 6.3.1 layout syntax: the elements in table order, each range checked
// as it is read; from `level` on, the level limits of Annex A apply.

import { LEVELS, SAMPLE_MAX, SAMPLE_MIN, type Level } from "../levels.js";
import type { BitReader } from "./bits.js";
import { se, u, ue } from "./fields.js";

export const MBMC_VERSION = 1;
// 8.1.3 A stream names a layout by the first 8 bytes of the layout unit's SHA-256
export const LAYOUT_HASH_BYTES = 8;
const S32_MIN = -(2 ** 31);
const S32_MAX = 2 ** 31 - 1;

export interface JointSyntax {
  name_base: number;                      // 0: joint_name is the joint's own; else spliced (7.3.4)
  joint_name: string;                     // after sequenceInfo: the joint's name (7.3.4)
  splice_start: number;
  splice_delete: number;
  splice_insert: string;
  joint_parent_up: number;                // steps up the previous joint's ancestry (7.3.4)
  joint_parent: number;                   // after sequenceInfo: the parent's index, -1 for none
  offset_from_base: number;               // 0: offsets as coded; else predicted from the base (7.3.4)
  offset: [number, number, number];       // units of 10^offset_exponent length_unit; after sequenceInfo, predicted
  channels_as_previous: number;
  channel_type: number[];                 // after sequenceInfo: the joint's channels (7.3.4)
  end_site: [number, number, number] | null;
}

export interface GroupSyntax {
  group_name: string;
  group_mode: number;
  group_dofs_contiguous: number;
  group_dof: number[];     // 7.3.3 the group's DOFs (a contiguous run expanded)
  lag_bits: number;
  blend_length: number;    // inferred 0 unless gesture or hybrid (7.3.3)
  num_coeffs: number;      // inferred 0 unless hybrid
  rotation_coeff_step: number[];
  translation_coeff_step: number[];
  base_qp: number;         // transform groups only; inferred 0 otherwise
}

/** 6.3.1 The layout: inline in the sequence header, or a layout unit named by hash. */
export interface LayoutSyntax {
  length_unit: string;
  offset_exponent: number;     // 0 when skeleton_present is 0 (no offsets)
  joints: JointSyntax[] | null; // null: skeleton_present is 0
  dof_name: string[] | null;   // present only without a skeleton
  num_dofs: number;
  dof_kind: number[];          // coded only without a skeleton; after sequenceInfo, every DOF's
  dof_steps_uniform: number;
  rotation_step: [number, number] | null;     // (mantissa, exponent) when dof_steps_uniform
  translation_step: [number, number] | null;
  dof_step_mantissa: number[]; // per DOF when dof_steps_uniform is 0, else empty
  dof_step_exponent: number[];
  dof_qp_delta: number[];
  dof_default_delta: number[]; // 0 for every DOF when dof_defaults_present is 0
  dictionary_hash: Uint8Array | null; // 7.3.6: the name of the layout's dictionary; null: none
}

export interface SequenceHeaderSyntax extends LayoutSyntax {
  mbmc_version: number;
  profile: number;
  level: number;
  frame_rate_num: number;
  frame_rate_den: number;
  num_frames: number | null;   // null: frame_count_present is 0 (open-ended)
  layout_hash: Uint8Array | null; // null: the layout is inline
  offset_deltas: OffsetDeltaSyntax[] | null; // null: offset_deltas_present absent or 0
  groups: GroupSyntax[];
}

/** 6.3.5 One joint's offset deltas (and its end site's, when it has one). */
export interface OffsetDeltaSyntax {
  offset: [number, number, number];
  end_site: [number, number, number] | null;
}

/** Finds and parses a layout named by hash (8.1.3). */
export type LayoutResolver = (hash: Uint8Array, L: Level) => LayoutSyntax;

function xyz(r: BitReader, prefix: string): [number, number, number] {
  return [se(r, `${prefix}_x`, S32_MIN, S32_MAX), se(r, `${prefix}_y`, S32_MIN, S32_MAX),
          se(r, `${prefix}_z`, S32_MIN, S32_MAX)];
}

function step(r: BitReader, prefix: string): [number, number] {
  return [ue(r, `${prefix}_mantissa`, 1, 2 ** 20), se(r, `${prefix}_exponent`, -12, 6)];
}

export function parseLayout(r: BitReader, L: Level): LayoutSyntax {
  // 6.3.1 layout( ): what the samples are (without trailing bits: the caller reads them)
  const length_unit = r.string("length_unit");
  const skeleton_present = u(r, 1, "skeleton_present");
  let joints: JointSyntax[] | null = null;
  let offset_exponent = 0;
  if (skeleton_present) {
    offset_exponent = se(r, "offset_exponent", -9, 3);
    const num_joints = ue(r, "num_joints", 1, L.MaxJoints, "level");
    joints = [];
    for (let n = 0; n < num_joints; n++) {
      const name_base = ue(r, "name_base", 0, n);
      const joint_name = name_base === 0 ? r.name("joint_name") : "";
      const splice_start = name_base !== 0 ? ue(r, "splice_start", 0, 64) : 0;
      const splice_delete = name_base !== 0 ? ue(r, "splice_delete", 0, 64) : 0;
      const splice_insert = name_base !== 0 ? r.name("splice_insert") : "";
      const joint_parent_up = ue(r, "joint_parent_up", 0, n);
      const offset_from_base = name_base !== 0 ? ue(r, "offset_from_base", 0, 4) : 0;
      const offset = xyz(r, "offset");
      const channels_as_previous = n > 0 ? u(r, 1, "channels_as_previous") : 0;
      const channel_type: number[] = [];
      if (!channels_as_previous) {
        const num_channels = u(r, 3, "num_channels", 0, 6);
        for (let c = 0; c < num_channels; c++) channel_type.push(u(r, 3, "channel_type", 0, 5));
      }
      const end_site = u(r, 1, "end_site_present") ? xyz(r, "end_site") : null;
      joints.push({ name_base, joint_name, splice_start, splice_delete, splice_insert, joint_parent_up,
                    joint_parent: -1,
                    offset_from_base, offset, channels_as_previous, channel_type, end_site });
    }
  }
  const num_dofs = ue(r, "num_dofs", 1, L.MaxDofs, "level");
  const dof_steps_uniform = u(r, 1, "dof_steps_uniform");
  const rotation_step = dof_steps_uniform ? step(r, "rotation_step") : null;
  const translation_step = dof_steps_uniform ? step(r, "translation_step") : null;
  const dof_defaults_present = u(r, 1, "dof_defaults_present");
  const dof_name: string[] | null = skeleton_present ? null : [];
  const dof_kind: number[] = [];
  const dof_step_mantissa: number[] = [];
  const dof_step_exponent: number[] = [];
  const dof_qp_delta: number[] = [];
  const dof_default_delta: number[] = [];
  for (let i = 0; i < num_dofs; i++) {
    if (dof_name) dof_name.push(r.name("dof_name"));
    if (!skeleton_present) dof_kind.push(u(r, 1, "dof_kind"));
    if (!dof_steps_uniform) {
      dof_step_mantissa.push(ue(r, "dof_step_mantissa", 1, 2 ** 20));
      dof_step_exponent.push(se(r, "dof_step_exponent", -12, 6));
    }
    dof_qp_delta.push(se(r, "dof_qp_delta", -64, 64));
    dof_default_delta.push(dof_defaults_present ? se(r, "dof_default_delta", SAMPLE_MIN - SAMPLE_MAX, SAMPLE_MAX - SAMPLE_MIN) : 0);
  }
  // 7.3.6 The layout's dictionary, named like a layout by the first bytes of its SHA-256
  const dictionary_hash = u(r, 1, "dictionary_present") ? r.bytes(LAYOUT_HASH_BYTES, "dictionary_hash") : null;
  return { length_unit, offset_exponent, joints, num_dofs, dof_name, dof_kind, dof_steps_uniform, rotation_step, translation_step,
           dof_step_mantissa, dof_step_exponent, dof_qp_delta, dof_default_delta, dictionary_hash };
}

export function parseSequenceHeader(r: BitReader, resolveLayout: LayoutResolver): SequenceHeaderSyntax {
  // 6.3 Sequence header syntax (trailing_bits included): the stream's own fields, the
  // layout (inline, or named by hash and found by resolveLayout), then the groups
  const mbmc_version = u(r, 8, "mbmc_version", 1, 1, "profile");
  const profile = u(r, 8, "profile", 0, 2, "profile");
  const level = u(r, 8, "level", 1, 3, "level");
  const L: Level = LEVELS[level];
  const frame_rate_num = ue(r, "frame_rate_num", 1, 2 ** 20);
  const frame_rate_den = ue(r, "frame_rate_den", 1, 2 ** 20);
  const frame_count_present = u(r, 1, "frame_count_present");
  const num_frames = frame_count_present ? ue(r, "num_frames", 2, L.MaxFrames, "level") : null;
  const layout_ref_present = u(r, 1, "layout_ref_present");
  const layout_hash = layout_ref_present ? r.bytes(LAYOUT_HASH_BYTES, "layout_hash") : null;
  const layout = layout_hash ? resolveLayout(layout_hash, L) : parseLayout(r, L);
  // 6.3.5 offset deltas: the clip's skeleton differs from the named layout's in its offsets
  let offset_deltas: OffsetDeltaSyntax[] | null = null;
  if (layout_hash && layout.joints && u(r, 1, "offset_deltas_present")) {
    offset_deltas = layout.joints.map((j) => ({
      offset: xyz(r, "offset_delta"), end_site: j.end_site ? xyz(r, "end_site_delta") : null,
    }));
  }
  const num_dofs = layout.num_dofs;
  const num_groups = ue(r, "num_groups", 1, L.MaxGroups, "level");
  const groups: GroupSyntax[] = [];
  for (let g = 0; g < num_groups; g++) {
    const group_name = r.name("group_name");
    const group_mode = u(r, 2, "group_mode", 0, 3, "profile");
    const group_dofs_contiguous = u(r, 1, "group_dofs_contiguous");
    const group_dof: number[] = [];
    if (group_dofs_contiguous) {
      const group_first_dof = ue(r, "group_first_dof", 0, num_dofs - 1);
      const group_num_dofs = ue(r, "group_num_dofs", 1, num_dofs - group_first_dof);
      for (let j = 0; j < group_num_dofs; j++) group_dof.push(group_first_dof + j);
    } else {
      const group_num_dofs = ue(r, "group_num_dofs", 1, num_dofs);
      for (let j = 0; j < group_num_dofs; j++) group_dof.push(ue(r, "group_dof", 0, num_dofs - 1));
    }
    const lag_bits = u(r, 4, "lag_bits", 0, L.MaxLagBits, "level");
    const blend_length = group_mode === 1 || group_mode === 2 ? ue(r, "blend_length", 0, L.MaxBlendLength, "level") : 0;
    let num_coeffs = 0;
    const rotation_coeff_step: number[] = [];
    const translation_coeff_step: number[] = [];
    if (group_mode === 2) {
      num_coeffs = u(r, 4, "num_coeffs", 1, L.MaxCoeffs, "level");
      for (let k = 0; k < num_coeffs; k++) {
        rotation_coeff_step.push(ue(r, "rotation_coeff_step", 1, 2 ** 20));
        translation_coeff_step.push(ue(r, "translation_coeff_step", 1, 2 ** 20));
      }
    }
    const base_qp = group_mode === 3 ? u(r, 7, "base_qp") : 0;
    groups.push({ group_name, group_mode, group_dofs_contiguous, group_dof, lag_bits, blend_length, num_coeffs,
                  rotation_coeff_step, translation_coeff_step, base_qp });
  }
  r.trailingBits();
  return { mbmc_version, profile, level, frame_rate_num, frame_rate_den, num_frames, layout_hash, ...layout,
           offset_deltas, groups };
}
