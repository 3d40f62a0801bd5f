// Descriptors (clause 4.10): bit-level reading of header payloads, most
// significant bit first, bit position 0 at the payload's first bit.

import { BitstreamError, ErrorClass } from "../errors.js";
import { LITERAL_PIECE, NAME_WORDS } from "../tables/constant_tables.js";

export const UE_MAX_LEADING_ZEROS = 32;
export const MAX_STRING_BYTES = 64;

const UTF8 = new TextDecoder("utf-8", { fatal: true });
const NAME_WORD_BYTES: Uint8Array[] = NAME_WORDS.map((w) => new TextEncoder().encode(w));

export class BitReader {
  pos = 0; // bit position within data

  constructor(readonly data: Uint8Array, readonly unit: string, readonly baseOffset: number) {}

  get bitsLeft(): number {
    return 8 * this.data.length - this.pos;
  }

  error(message: string, element: string | undefined, errorClass: ErrorClass = "syntax", at = this.pos): BitstreamError {
    return new BitstreamError(errorClass, message,
      { byteOffset: this.baseOffset + (at >> 3), bitOffset: at, unit: this.unit, element });
  }

  readBit(element?: string): number {
    // 4.10.1 f(1); reading past the end of the payload is an error of class truncated
    if (this.pos >= 8 * this.data.length) throw this.error("read past the end of the unit payload", element, "truncated");
    const bit = (this.data[this.pos >> 3] >> (7 - (this.pos & 7))) & 1;
    this.pos++;
    return bit;
  }

  u(n: number, element?: string): number {
    // 4.10.1 u(n): unsigned n-bit integer, most significant bit first (n <= 32; a
    // multiplication, not a shift, so that 32-bit values stay unsigned)
    if (n > this.bitsLeft) throw this.error(`u(${n}) needs ${n} bits, ${this.bitsLeft} left`, element, "truncated");
    let value = 0;
    let pos = this.pos;
    let left = n;
    while (left > 0) {
      const inByte = 8 - (pos & 7);
      const take = inByte < left ? inByte : left;
      const bits = (this.data[pos >> 3] >> (inByte - take)) & ((1 << take) - 1);
      value = value * (1 << take) + bits;
      pos += take;
      left -= take;
    }
    this.pos = pos;
    return value;
  }

  ue(element?: string): number {
    // 4.10.2 ue(v): Exp-Golomb code of order 0; a prefix of more than 32 zero bits is a range error
    let leadingZeros = 0;
    while (this.readBit(element) === 0) {
      leadingZeros++;
      if (leadingZeros > UE_MAX_LEADING_ZEROS) throw this.error("ue(v) prefix longer than 32 bits", element, "range");
    }
    return 2 ** leadingZeros - 1 + this.u(leadingZeros, element);
  }

  se(element?: string): number {
    // 4.10.3 se(v): 1 -> 1, 2 -> -1, 3 -> 2, ...
    const k = this.ue(element);
    return k % 2 === 1 ? (k + 1) / 2 : -(k / 2);
  }

  string(element?: string): string {
    // 4.10.4 string: a ue(v) byte count (at most 64), then the bytes of its UTF-8 encoding
    return this.utf8(this.stringBytes(element), element, "string");
  }

  name(element?: string): string {
    // 4.10.4 name: a ue(v) piece count (at most 64), then per piece u(7), a word of Table B.5
    // or (LITERAL_PIECE) a string; the spelled length is checked as it grows
    const count = this.ue(element);
    if (count > MAX_STRING_BYTES) throw this.error(`name has ${count} pieces, more than ${MAX_STRING_BYTES}`, element, "range");
    const raw: number[] = [];
    for (let i = 0; i < count; i++) {
      const piece = this.u(7, element);
      raw.push(...(piece === LITERAL_PIECE ? this.stringBytes(element) : NAME_WORD_BYTES[piece]));
      if (raw.length > MAX_STRING_BYTES) throw this.error(`name is longer than ${MAX_STRING_BYTES} bytes`, element, "range");
    }
    return this.utf8(Uint8Array.from(raw), element, "name");
  }

  private stringBytes(element?: string): Uint8Array {
    const length = this.ue(element);
    if (length > MAX_STRING_BYTES) throw this.error(`string length ${length} exceeds ${MAX_STRING_BYTES}`, element, "range");
    const raw = new Uint8Array(length);
    for (let i = 0; i < length; i++) raw[i] = this.u(8, element);
    return raw;
  }

  private utf8(raw: Uint8Array, element: string | undefined, what: string): string {
    try {
      return UTF8.decode(raw);
    } catch {
      throw this.error(`${what} is not valid UTF-8`, element, "syntax");
    }
  }

  bytes(n: number, element?: string): Uint8Array {
    // 4.10.4 b(n): n bytes, each u(8)
    const out = new Uint8Array(n);
    for (let i = 0; i < n; i++) out[i] = this.u(8, element);
    return out;
  }

  trailingBits(element = "trailing_bits"): void {
    // 4.10.5 trailing_bits: a one bit, then zero bits up to a byte boundary
    if (this.readBit(element) !== 1) throw this.error("trailing_one_bit is not 1", element);
    while (this.pos & 7) {
      if (this.readBit(element) !== 0) throw this.error("trailing zero bit is not 0", element);
    }
  }

  /** The bytes after the current (byte-aligned) position. */
  remaining(): Uint8Array {
    return this.data.subarray(this.pos >> 3);
  }
}
