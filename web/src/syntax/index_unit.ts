// 6.9 Index unit syntax: the random access points after frame 0, as deltas

import type { Level } from "../levels.js";
import type { BitReader } from "./bits.js";
import { ue } from "./fields.js";

export interface IndexPoint {
  point_frame_delta: number;
  point_offset_delta: number;
}

export function parseIndex(r: BitReader, L: Level): IndexPoint[] {
  // 6.9 index_unit( ): num_points ue(v) in 0..MaxIndexPoints (level), then per point
  // point_frame_delta ue(v) in 1..MaxFrames-1 and point_offset_delta ue(v) in 1..2^32, trailing_bits
  const n = ue(r, "num_points", 0, L.MaxIndexPoints, "level");
  const points: IndexPoint[] = [];
  for (let i = 0; i < n; i++) {
    const point_frame_delta = ue(r, "point_frame_delta", 1, L.MaxFrames - 1);
    const point_offset_delta = ue(r, "point_offset_delta", 1, 2 ** 32);
    points.push({ point_frame_delta, point_offset_delta });
  }
  r.trailingBits();
  return points;
}
