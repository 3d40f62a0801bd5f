// 6.7 Segment data header syntax; the arithmetic-coded segment_data( ) of 9.8
// follows from the next byte to the end of the payload.

import type { Level } from "../levels.js";
import type { BitReader } from "./bits.js";
import { u, ue } from "./fields.js";

export interface SegmentDataHeaderSyntax {
  seg_group: number;
  first_frame: number;
  random_access: number;
  num_segments: number;
}

export function parseSegmentDataHeader(r: BitReader, L: Level): SegmentDataHeaderSyntax {
  // 6.7 segment_data_header( )
  const seg_group = ue(r, "seg_group", 0, L.MaxGroups - 1);
  const first_frame = ue(r, "first_frame", 0, L.MaxFrames - 1, "level");
  const random_access = u(r, 1, "random_access");
  const num_segments = ue(r, "num_segments", 1, L.MaxSegmentsPerUnit, "level");
  r.trailingBits();
  return { seg_group, first_frame, random_access, num_segments };
}
