// 9.3 - 9.6 The range decoder. R and V are unsigned 32-bit values held in
// JavaScript numbers; ">>> 0" is where C's uint32_t would wrap.

import { BitstreamError, type ErrorClass } from "../errors.js";
import { adapt, PROB_BITS, type Context } from "./context.js";

const RANGE_TOP = 2 ** 24;
const INIT_BYTES = 4;
export const MAX_OVERREAD = 4;

export class RangeDecoder {
  R = 0xffffffff;
  V = 0;
  pos = 0; // 9.3 bytes read so far, including those read past the end

  constructor(private readonly payload: Uint8Array, private readonly unitName: string,
              private readonly baseOffset: number) {
    // 9.3 Decoder state and initialisation: V from four bytes, V < R required
    for (let i = 0; i < INIT_BYTES; i++) this.V = this.V * 256 + this.readByte();
    if (this.V >= this.R) {
      throw this.error("syntax", "arithmetic decoder initial value V = 0xFFFFFFFF is not below the range: "
        + "the payload starts with FF FF FF FF");
    }
  }

  readByte(): number {
    // 9.3 Byte reading: a read at or past the end returns 0 and counts as an overread;
    // the 5th overread is an error of class truncated
    if (this.pos < this.payload.length) return this.payload[this.pos++];
    if (this.pos - this.payload.length + 1 > MAX_OVERREAD) {
      throw this.error("truncated", `arithmetic-coded payload is truncated: more than ${MAX_OVERREAD} bytes `
        + `read past its end (${this.payload.length} bytes)`, this.baseOffset + this.payload.length);
    }
    this.pos++;
    return 0;
  }

  decodeBit(ctx: Context): number {
    // 9.4 Decoding a context-coded bit
    const bound = (this.R >>> PROB_BITS) * ctx.p;
    let bit: number;
    if (this.V < bound) {
      bit = 0;
      this.R = bound;
    } else {
      bit = 1;
      this.V -= bound;
      this.R -= bound;
    }
    adapt(ctx, bit);
    while (this.R < RANGE_TOP) this.renormalise();
    return bit;
  }

  decodeBypass(): number {
    // 9.5 Decoding a bypass bit; V < R is checked after the subtraction of a 1 bit
    this.R = this.R >>> 1;
    let bit = 0;
    if (this.V >= this.R) {
      bit = 1;
      this.V -= this.R;
      if (this.V >= this.R) {
        throw this.error("syntax", "arithmetic decoder value V reached the range R in a bypass bit: the payload is corrupt");
      }
    }
    while (this.R < RANGE_TOP) this.renormalise();
    return bit;
  }

  private renormalise(): void {
    // 9.6 Renormalisation: one step, R and V shifted left by 8 bits, a payload byte into V
    this.R = (this.R * 256) % 4294967296;
    this.V = (this.V * 256 + this.readByte()) % 4294967296;
  }

  error(cls: ErrorClass, message: string, byteOffset?: number): BitstreamError {
    // 9.3 Where an error is reported (not part of the decoding process)
    return new BitstreamError(cls, message, {
      byteOffset: byteOffset ?? this.baseOffset + Math.min(this.pos, this.payload.length),
      unit: this.unitName,
    });
  }
}
