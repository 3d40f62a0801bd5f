// E.2 Error classes: every stream error a decoder reports carries one of these.
export const ERROR_CLASSES = ["crc", "truncated", "range", "level", "profile", "syntax", "missing_table"] as const;
export type ErrorClass = (typeof ERROR_CLASSES)[number];

export interface ErrorPlace {
  path?: string;
  byteOffset?: number;
  bitOffset?: number;
  unit?: string;
  element?: string;
}

/** A stream violates the specification. `errorClass` is the conformance class
 * of Annex E.2; the rest says where, as the reference decoder says it. */
export class BitstreamError extends Error {
  readonly errorClass: ErrorClass;
  readonly place: ErrorPlace;

  constructor(errorClass: ErrorClass, message: string, place: ErrorPlace = {}) {
    super(message);
    this.name = "BitstreamError";
    this.errorClass = errorClass;
    this.place = place;
  }

  /** `FILE, byte N, bit B, unit U, element E: [class] message`, the reference decoder's form. */
  describe(): string {
    const p = this.place;
    const parts: string[] = [];
    if (p.path) parts.push(p.path);
    if (p.byteOffset !== undefined) parts.push(`byte ${p.byteOffset}`);
    if (p.bitOffset !== undefined) parts.push(`bit ${p.bitOffset}`);
    if (p.unit) parts.push(`unit ${p.unit}`);
    if (p.element) parts.push(`element ${p.element}`);
    const text = `[${this.errorClass}] ${this.message}`;
    return parts.length ? `${parts.join(", ")}: ${text}` : text;
  }

  withPath(path: string): BitstreamError {
    return new BitstreamError(this.errorClass, this.message, { ...this.place, path });
  }
}
