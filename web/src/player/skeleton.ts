// Forward kinematics for the player (informative): world positions of joints
// and end sites, BVH convention as mbmc.motion.fk: a joint's translation is its
// OFFSET with position channels replacing their axes; its rotation is
// R_first R_second R_third in channel order, degrees, right-handed.

import { CHANNEL_TYPES, type SequenceInfo } from "../index.js";

export interface SkeletonJoint {
  name: string;
  parent: number;                     // -1 for a root
  offset: [number, number, number];   // length units
  channels: string[];                 // BVH channel names, in file order
  endSite: [number, number, number] | null;
}

/** The skeleton of a stream's sequence header (offsets are coded in 10^offset_exponent length units). */
export function streamSkeleton(seq: SequenceInfo): SkeletonJoint[] | null {
  const joints = seq.header.joints;
  if (!joints) return null;
  const unit = 10 ** seq.header.offset_exponent;
  const scale = (v: [number, number, number]): [number, number, number] => [v[0] * unit, v[1] * unit, v[2] * unit];
  return joints.map((j) => ({
    name: j.joint_name, parent: j.joint_parent, offset: scale(j.offset),
    channels: j.channel_type.map((c) => CHANNEL_TYPES[c]), endSite: j.end_site ? scale(j.end_site) : null,
  }));
}

/** Parent point of every point: joints, then the end sites in joint order. */
export function pointParents(joints: SkeletonJoint[]): number[] {
  const parents = joints.map((j) => j.parent);
  joints.forEach((j, i) => { if (j.endSite) parents.push(i); });
  return parents;
}

const AXIS: Record<string, number> = { X: 0, Y: 1, Z: 2 };

/** Each channel of a joint as a code: axis (0..2) for a rotation, 3 + axis for a position. */
function channelCodes(joint: SkeletonJoint): Int8Array {
  return Int8Array.from(joint.channels, (name) => AXIS[name[0]] + (name.endsWith("position") ? 3 : 0));
}

/** Positions of every point for every frame: out[(f * points + p) * 3 + axis].
 * `values` holds frames x DOFs real values (degrees, length units). The channel
 * names are read once, outside the frame loop: the page runs this on every frame
 * of the decoded and the reference motion before its first pose is drawn. */
export function forwardKinematics(joints: SkeletonJoint[], values: Float64Array, frames: number, dofs: number): Float32Array {
  const points = pointParents(joints).length;
  const out = new Float32Array(frames * points * 3);
  const rot = new Float64Array(joints.length * 9);
  const pos = new Float64Array(joints.length * 3);
  const R = new Float64Array(9);
  const t = new Float64Array(3);
  const codes = joints.map(channelCodes);
  const toRadians = Math.PI / 180;
  for (let f = 0; f < frames; f++) {
    let dof = f * dofs;
    let end = joints.length;
    for (let i = 0; i < joints.length; i++) {
      const j = joints[i], code = codes[i];
      t[0] = j.offset[0]; t[1] = j.offset[1]; t[2] = j.offset[2];
      for (let c = 0; c < code.length; c++) if (code[c] >= 3) t[code[c] - 3] = values[dof + c];
      if (j.parent < 0) {
        pos[3 * i] = t[0]; pos[3 * i + 1] = t[1]; pos[3 * i + 2] = t[2];
        R.fill(0); R[0] = 1; R[4] = 1; R[8] = 1;
      } else {
        const q = 9 * j.parent;
        for (let a = 0; a < 3; a++) {
          pos[3 * i + a] = pos[3 * j.parent + a] + rot[q + 3 * a] * t[0] + rot[q + 3 * a + 1] * t[1] + rot[q + 3 * a + 2] * t[2];
        }
        for (let k = 0; k < 9; k++) R[k] = rot[q + k];
      }
      for (let c = 0; c < code.length; c++) if (code[c] < 3) rotateInPlace(R, code[c], values[dof + c] * toRadians);
      rot.set(R, 9 * i);
      const o = (f * points + i) * 3;
      out[o] = pos[3 * i]; out[o + 1] = pos[3 * i + 1]; out[o + 2] = pos[3 * i + 2];
      if (j.endSite) {
        const e = j.endSite;
        const q = (f * points + end) * 3;
        for (let a = 0; a < 3; a++) out[q + a] = pos[3 * i + a] + R[3 * a] * e[0] + R[3 * a + 1] * e[1] + R[3 * a + 2] * e[2];
        end++;
      }
      dof += code.length;
    }
  }
  return out;
}

/** M <- M R_axis(angle), row-major 3x3. */
function rotateInPlace(M: Float64Array, axis: number, angle: number): void {
  // Right-multiplying by the rotation about `axis` changes the columns of the other two
  // axes (i, j), taken cyclically so that the rotation turns e_i towards e_j.
  const i = (axis + 1) % 3, k = (axis + 2) % 3;
  const c = Math.cos(angle), s = Math.sin(angle);
  for (let r = 0; r < 3; r++) {
    const mi = M[3 * r + i], mk = M[3 * r + k];
    M[3 * r + i] = mi * c + mk * s;
    M[3 * r + k] = mk * c - mi * s;
  }
}
