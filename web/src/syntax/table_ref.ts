// 6.6 Table reference unit syntax

import { UNIT_GESTURE_TABLE, UNIT_POSTURE_TABLE } from "./units.js";
import type { BitReader } from "./bits.js";
import { u } from "./fields.js";

export interface TableRefSyntax {
  ref_unit_type: number;
  ref_hash: Uint8Array;
}

export function parseTableRef(r: BitReader): TableRefSyntax {
  // 6.6 table_ref_unit( ): ref_unit_type u(8) in 0x02..0x03, ref_hash b(32), trailing_bits
  const ref_unit_type = u(r, 8, "ref_unit_type", UNIT_POSTURE_TABLE, UNIT_GESTURE_TABLE);
  const ref_hash = r.bytes(32, "ref_hash");
  r.trailingBits();
  return { ref_unit_type, ref_hash };
}
