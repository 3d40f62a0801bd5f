// 9.2 Probability model: p, the probability that the next bit is 0 in units of
// 2^-15, and n, the bits coded so far, saturating at COUNT_MAX.

export const PROB_BITS = 15;
export const PROB_ONE = 1 << PROB_BITS;
export const PROB_MIN = 32;
export const ADAPT_LIMIT = 64;
export const COUNT_MAX = ADAPT_LIMIT - 2;
export const PROB_INIT = PROB_ONE >> 1;

export class Context {
  // 9.2 Probability model: initial state of a context
  p = PROB_INIT;
  n = 0;
}

export function adapt(ctx: Context, bit: number): void {
  // 9.2 Probability model: adaptation with divisor d = n + 2 after coding one bit
  const d = ctx.n + 2;
  let p = bit === 0 ? ctx.p + (((PROB_ONE - ctx.p) / d) | 0) : ctx.p - ((ctx.p / d) | 0);
  if (p < PROB_MIN) p = PROB_MIN;
  if (p > PROB_ONE - PROB_MIN) p = PROB_ONE - PROB_MIN;
  ctx.p = p;
  if (ctx.n < COUNT_MAX) ctx.n++;
}

export function newContexts(count: number): Context[] {
  // 9.2 Probability model: a set of contexts, each in the initial state
  const out: Context[] = new Array(count);
  for (let i = 0; i < count; i++) out[i] = new Context();
  return out;
}
