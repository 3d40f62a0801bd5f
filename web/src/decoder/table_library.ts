// 8.1.4 The table library: table (and 8.1.3 layout) unit payloads named by the SHA-256 of the
// payload, from table files (streams holding a sequence header and tables).

import { hex, sha256 } from "../syntax/sha256.js";
import { splitUnits, UNIT_GESTURE_TABLE, UNIT_LAYOUT, UNIT_POSTURE_TABLE } from "../syntax/units.js";

export interface LibraryTable {
  unitType: number;
  payload: Uint8Array;
}

export class TableLibrary {
  private readonly tables = new Map<string, LibraryTable>();

  static hashName(hash: Uint8Array): string {
    return hex(hash);
  }

  add(unitType: number, payload: Uint8Array): string {
    // 8.1.4 A table is named by the SHA-256 of its unit payload
    const name = hex(sha256(payload));
    this.tables.set(name, { unitType, payload });
    return name;
  }

  /** Add the table and layout units of a table file; its other units are ignored. */
  addFile(data: Uint8Array, path?: string): void {
    // 8.1.4 A decoder may be given its library as table files (tables and layouts, 8.1.3)
    for (const unit of splitUnits(data, path)) {
      const t = unit.unitType;
      if (t === UNIT_POSTURE_TABLE || t === UNIT_GESTURE_TABLE || t === UNIT_LAYOUT) this.add(t, unit.payload);
    }
  }

  get(hash: Uint8Array): LibraryTable | undefined {
    return this.tables.get(hex(hash));
  }

  /** 8.1.3 The layout units whose SHA-256 begins with ``name`` (a stream's layout_hash). */
  layoutsNamed(name: Uint8Array): LibraryTable[] {
    const prefix = hex(name);
    return [...this.tables].filter(([full, t]) => t.unitType === UNIT_LAYOUT && full.startsWith(prefix)).map(([, t]) => t);
  }

  /** 7.3.6 The gesture_table units whose SHA-256 begins with ``name`` (a layout's dictionary_hash). */
  gestureTablesNamed(name: Uint8Array): LibraryTable[] {
    const prefix = hex(name);
    return [...this.tables].filter(([full, t]) => t.unitType === UNIT_GESTURE_TABLE && full.startsWith(prefix)).map(([, t]) => t);
  }

  get size(): number {
    return this.tables.size;
  }
}
