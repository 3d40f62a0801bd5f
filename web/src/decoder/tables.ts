// 8.3 Posture and gesture tables: parsing with the checks that precede the
// entries, and the table values.

import { BitstreamError } from "../errors.js";
import { SAMPLE_MAX } from "../levels.js";
import { BitReader } from "../syntax/bits.js";
import { parseTableHeader, type TableHeaderSyntax } from "../syntax/table_header.js";
import type { Unit } from "../syntax/units.js";
import type { SequenceInfo } from "./sequence.js";

/** A posture table: entries[m][j]. */
export interface PostureTable {
  kind: "posture";
  entries: Int32Array[];
}

/** A gesture table: sample t of DOF j of entry m is entries[m][j][t] (a column per DOF,
 * the form the time warp of 8.5.3 reads). */
export interface GestureTable {
  kind: "gesture";
  length: number;
  entries: Int32Array[][];
}

function rangeError(message: string, unit: Unit, name: string, element: string): BitstreamError {
  return new BitstreamError("range", message, { byteOffset: unit.payloadOffset, unit: name, element });
}

export function checkTableGroup(t: TableHeaderSyntax, seq: SequenceInfo, unit: Unit, name: string): number {
  // 8.3.2 A table belongs to one group and has exactly that group's DOFs
  const g = t.table_group;
  if (g >= seq.groups.length) throw rangeError(`table_group ${g} but the sequence has ${seq.groups.length} groups`, unit, name, "table_group");
  if (t.table_num_dofs !== seq.groups[g].dofs.length) {
    throw rangeError(`table has ${t.table_num_dofs} DOFs, group ${g} has ${seq.groups[g].dofs.length}`, unit, name, "table_num_dofs");
  }
  return g;
}

export function checkColumns(t: TableHeaderSyntax, unit: Unit, name: string): void {
  // 8.3.1 Every value a column can code lies in the sample range
  t.column_min.forEach((min, j) => {
    if (min + 2 ** t.column_bits[j] - 1 > SAMPLE_MAX) {
      throw rangeError(`column ${j}: column_min + 2^column_bits - 1 exceeds SampleMax`, unit, name, "column_bits");
    }
  });
}

export function readTableRows(r: BitReader, rows: number, t: TableHeaderSyntax): Int32Array[] {
  // 8.3.1 Table sample values: rows of table_num_dofs values, column_min[j] + u(column_bits[j]);
  // a column of 0 bits holds column_min in every row and occupies no bits
  const coded = t.column_bits.map((b, j) => (b > 0 ? j : -1)).filter((j) => j >= 0);
  const template = Int32Array.from(t.column_min);
  const out: Int32Array[] = new Array(rows);
  for (let row = 0; row < rows; row++) {
    const values = template.slice();
    for (const j of coded) values[j] = t.column_min[j] + r.u(t.column_bits[j], "entry_value");
    out[row] = values;
  }
  r.trailingBits();
  return out;
}

export function parseTable(posture: boolean, payload: Uint8Array, seq: SequenceInfo, unit: Unit,
                           name: string): [number, PostureTable | GestureTable] {
  // 8.1.4 / 8.3.1 A table unit: the fields before the entries; the MaxTableSamples, group
  // and column checks; the rows; nothing may follow the trailing bits
  const r = new BitReader(payload, name, unit.payloadOffset);
  const t = parseTableHeader(r, posture, seq.level);
  const rows = t.num_entries * t.entry_length;
  if (rows * t.table_num_dofs > seq.level.MaxTableSamples) {
    throw new BitstreamError("level", `${rows} x ${t.table_num_dofs} table samples exceed MaxTableSamples ${seq.level.MaxTableSamples}`,
      { byteOffset: unit.payloadOffset, unit: name, element: "num_entries" });
  }
  const g = checkTableGroup(t, seq, unit, name);
  checkColumns(t, unit, name);
  const tableRows = readTableRows(r, rows, t);
  if (r.bitsLeft) {
    throw new BitstreamError("syntax", `${r.bitsLeft >> 3} bytes after the end of the table`, { byteOffset: unit.payloadOffset, unit: name });
  }
  if (posture) return [g, { kind: "posture", entries: tableRows }];
  return [g, gestureTable(tableRows, t)];
}

export function gestureTable(rows: Int32Array[], t: TableHeaderSyntax): GestureTable {
  // 8.3.1 Gesture table: sample t of entry m is row m x entry_length + t
  const L = t.entry_length;
  const entries: Int32Array[][] = [];
  for (let m = 0; m < t.num_entries; m++) {
    const columns: Int32Array[] = [];
    for (let j = 0; j < t.table_num_dofs; j++) {
      const c = new Int32Array(L);
      for (let s = 0; s < L; s++) c[s] = rows[m * L + s][j];
      columns.push(c);
    }
    entries.push(columns);
  }
  return { kind: "gesture", length: L, entries };
}
