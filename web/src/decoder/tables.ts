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

export function readTableRows(r: BitReader, rows: number, t: TableHeaderSyntax): Int32Array {
  // 8.3.1 Table sample values: rows of table_num_dofs values, column_min[j] + u(column_bits[j]),
  // returned flat (row-major); a column of 0 bits holds column_min and occupies no bits.
  // The only error reading the rows can meet is running out of bits, so that is checked
  // once for all of them, and the bits are then read without a check per value.
  const K = t.table_num_dofs;
  const out = new Int32Array(rows * K);
  let rowBits = 0;
  for (const b of t.column_bits) rowBits += b;
  if (rows * rowBits > r.bitsLeft) {
    throw r.error(`the table's ${rows} rows need ${rows * rowBits} bits, ${r.bitsLeft} left`, "entry_value", "truncated");
  }
  const data = r.data;
  let pos = r.pos;
  for (let row = 0, o = 0; row < rows; row++) {
    for (let j = 0; j < K; j++, o++) {
      let n = t.column_bits[j];
      let value = 0;
      while (n > 0) {
        const inByte = 8 - (pos & 7);
        const take = inByte < n ? inByte : n;
        value = (value << take) | ((data[pos >> 3] >> (inByte - take)) & ((1 << take) - 1));  // n <= 24: 32-bit safe
        pos += take;
        n -= take;
      }
      out[o] = t.column_min[j] + value;
    }
  }
  r.pos = pos;
  r.trailingBits();
  return out;
}

function parseRows(posture: boolean, payload: Uint8Array, seq: SequenceInfo, unit: Unit, name: string,
                   check: (t: TableHeaderSyntax) => number): [number, TableHeaderSyntax, Int32Array] {
  // 8.3.1 A table unit: the fields before the entries; the MaxTableSamples check, then
  // ``check`` (the group's, 8.3.2, or the dictionary's, 7.3.6), then the column check; the
  // rows; nothing may follow the trailing bits
  const r = new BitReader(payload, name, unit.payloadOffset);
  const t = parseTableHeader(r, posture, seq.level);
  const rows = t.num_entries * t.entry_length;
  if (rows * t.table_num_dofs > seq.level.MaxTableSamples) {
    throw new BitstreamError("level", `${rows} x ${t.table_num_dofs} table samples exceed MaxTableSamples ${seq.level.MaxTableSamples}`,
      { byteOffset: unit.payloadOffset, unit: name, element: "num_entries" });
  }
  const g = check(t);
  checkColumns(t, unit, name);
  const tableRows = readTableRows(r, rows, t);
  if (r.bitsLeft) {
    throw new BitstreamError("syntax", `${r.bitsLeft >> 3} bytes after the end of the table`, { byteOffset: unit.payloadOffset, unit: name });
  }
  return [g, t, tableRows];
}

export function parseTable(posture: boolean, payload: Uint8Array, seq: SequenceInfo, unit: Unit,
                           name: string): [number, PostureTable | GestureTable] {
  // 8.1.4 / 8.3.1 A table unit, checked against its group (8.3.2)
  const [g, t, tableRows] = parseRows(posture, payload, seq, unit, name, (h) => checkTableGroup(h, seq, unit, name));
  if (posture) {
    const K = t.table_num_dofs;
    const entries = Array.from({ length: t.num_entries }, (_, m) => tableRows.subarray(m * K, (m + 1) * K));
    return [g, { kind: "posture", entries }];
  }
  return [g, gestureTable(tableRows, t)];
}

export function parseDictionary(payload: Uint8Array, seq: SequenceInfo, unit: Unit): GestureTable {
  // 7.3.6 The layout's dictionary: a gesture table of group 0 with every DOF of the layout,
  // parsed as 8.3.1 parses a table, at the stream's level
  const name = "dictionary";
  const [, t, tableRows] = parseRows(false, payload, seq, unit, name, (h) => {
    if (h.table_group !== 0) throw rangeError(`the dictionary's table_group is ${h.table_group}, not 0`, unit, name, "table_group");
    if (h.table_num_dofs !== seq.dofKinds.length) {
      throw rangeError(`the dictionary has ${h.table_num_dofs} DOFs, the layout ${seq.dofKinds.length}`, unit, name, "table_num_dofs");
    }
    return 0;
  });
  return gestureTable(tableRows, t);
}

export function groupDictionary(dictionary: GestureTable, dofs: number[]): GestureTable {
  // 7.3.6 A transform group predicts from the dictionary's columns of its own DOFs
  return { kind: "gesture", length: dictionary.length, entries: dictionary.entries.map((entry) => dofs.map((d) => entry[d])) };
}

export function gestureTable(rows: Int32Array, t: TableHeaderSyntax): GestureTable {
  // 8.3.1 Gesture table: sample t of entry m is row m x entry_length + t; stored as one
  // column of L samples per DOF (the time warp's operand), all in one array
  const L = t.entry_length;
  const K = t.table_num_dofs;
  const columns = new Int32Array(rows.length);
  const entries: Int32Array[][] = [];
  for (let m = 0, o = 0; m < t.num_entries; m++) {
    const entry: Int32Array[] = [];
    for (let j = 0; j < K; j++) {
      const c = columns.subarray(o, o + L);
      for (let s = 0; s < L; s++) c[s] = rows[(m * L + s) * K + j];
      entry.push(c);
      o += L;
    }
    entries.push(entry);
  }
  return { kind: "gesture", length: L, entries };
}
