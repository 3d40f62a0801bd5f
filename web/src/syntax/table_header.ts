// 6.4 Posture table unit and 6.5 gesture table unit: the fields before the
// entries. The entries are read by decoder/tables.ts (8.3.1) after the checks
// that must precede them.

import { SAMPLE_MAX, SAMPLE_MIN, type Level } from "../levels.js";
import type { BitReader } from "./bits.js";
import { se, u, ue } from "./fields.js";

export interface TableHeaderSyntax {
  table_group: number;
  table_num_dofs: number;
  num_entries: number;
  entry_length: number;   // gesture tables; 1 for posture tables (one row per entry)
  column_min: number[];
  column_bits: number[];
}

export function parseTableHeader(r: BitReader, posture: boolean, L: Level): TableHeaderSyntax {
  // 6.4 / 6.5 Table unit syntax up to the entries loop
  const table_group = ue(r, "table_group", 0, L.MaxGroups - 1);
  const table_num_dofs = ue(r, "table_num_dofs", 1, L.MaxDofs);
  const num_entries = posture
    ? ue(r, "num_entries", 1, L.MaxPostureEntries, "level")
    : ue(r, "num_entries", 1, L.MaxGestureEntries, "level");
  const entry_length = posture ? 1 : ue(r, "entry_length", 2, L.MaxGestureLength, "level");
  const column_min: number[] = [];
  const column_bits: number[] = [];
  for (let j = 0; j < table_num_dofs; j++) {
    column_min.push(se(r, "column_min", SAMPLE_MIN, SAMPLE_MAX));
    column_bits.push(u(r, 5, "column_bits", 0, 24));
  }
  return { table_group, table_num_dofs, num_entries, entry_length, column_min, column_bits };
}
