// The stream's facts shown beside the player (informative): duration, rates
// (whole stream, segment payload, tables), modes per group, units, level, profile.

import { MODE_NAMES, PROFILES, type Decoded } from "../index.js";

export interface Facts {
  frames: number;
  frameRate: number;
  duration: number;
  dofs: number;
  bytes: number;
  kbpsWhole: number;
  kbpsPayload: number;    // segment_data units
  kbpsTables: number;     // table and table_ref units in the stream
  referencedTableBytes: number;
  profile: string;
  level: number;
  groups: { name: string; mode: string; dofs: number }[];
  units: Record<string, number>;
}

/** decoded: what a decode gives, or an IntervalDecoder (the units come from their headers alone). */
export function streamFacts(decoded: Pick<Decoded, "frames" | "dofs" | "header" | "units">, streamBytes: number, referencedTableBytes: number): Facts {
  const h = decoded.header;
  const frameRate = h.frameRateNum / h.frameRateDen;
  const duration = decoded.frames / frameRate;
  let payload = 0, tables = 0;
  const units: Record<string, number> = {};
  for (const u of decoded.units) {
    units[u.name] = (units[u.name] ?? 0) + 1;
    if (u.name === "segment_data") payload += u.size;
    if (u.name === "posture_table" || u.name === "gesture_table" || u.name === "table_ref") tables += u.size;
  }
  const kbps = (bytes: number) => (8 * bytes) / duration / 1000;
  return {
    frames: decoded.frames, frameRate, duration, dofs: decoded.dofs, bytes: streamBytes,
    kbpsWhole: kbps(streamBytes), kbpsPayload: kbps(payload), kbpsTables: kbps(tables), referencedTableBytes,
    profile: `${h.profile} (${PROFILES[h.profile].name})`, level: h.level.level,
    groups: h.groups.map((g) => ({ name: g.name, mode: MODE_NAMES[g.mode], dofs: g.dofs.length })),
    units,
  };
}
