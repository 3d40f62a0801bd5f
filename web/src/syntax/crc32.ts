// 7.1 unit_crc: CRC-32/ISO-HDLC (the CRC of zlib.crc32): reflected polynomial
// 0xEDB88320, initial value and final XOR 0xFFFFFFFF.

const TABLE = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  return t;
})();

/** Continue a CRC over `data[start:end]`; start with crc = 0. */
export function crc32(data: Uint8Array, crc = 0, start = 0, end = data.length): number {
  // 7.1 unit_crc: CRC-32/ISO-HDLC of the bytes given, in order
  let c = (crc ^ 0xffffffff) >>> 0;
  for (let i = start; i < end; i++) c = TABLE[(c ^ data[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}
