// Reads JSON cases from stdin ([name, args] each) and prints the TypeScript
// decoder's result of each, one JSON array, for tests/test_web_decoder.py.
import { readFileSync } from "node:fs";
import * as t from "../dist/testing.js";

const cases = JSON.parse(readFileSync(0, "utf8"));
const out = cases.map(([name, args]) => {
  if (name === "hermite_segment") {
    const [v0, v1, s0, s1, lag] = args;
    const out = new Int32Array(lag);
    t.hermiteSegment(Int32Array.of(v0), Int32Array.of(v1), Float64Array.of(s0), Float64Array.of(s1), lag, out, 0);
    return Array.from(out);
  }
  if (name === "transform_segment") {
    const [prev, coeffs, lag, frames, distance] = args;
    const res = new Int32Array(lag * prev.length);
    const history = new t.History(prev.length);
    for (const frame of frames) history.push(Int32Array.from(frame), 0, 1);
    t.transformSegment(Int32Array.from(prev), coeffs.map((c) => Float64Array.from(c)), lag, res, 0, history, distance);
    return Array.from({ length: lag }, (_, i) => Array.from(res.subarray(i * prev.length, (i + 1) * prev.length)));
  }
  if (name === "history") {
    // pushes of [n frames of one sample] each, then the sample `back` frames before the last
    const [pushes, backs] = args;
    const history = new t.History(1);
    for (const chunk of pushes) history.push(Int32Array.from(chunk), 0, chunk.length);
    return backs.map((back) => history.at(back, 0));
  }
  if (name === "warp_sample") return t.warpSample(Int32Array.from(args[0]), args[1], args[2]);
  if (name === "inverse_dct") {
    const res = new Float64Array(args[1]);
    t.inverseDct(args[0], args[1], res);
    return Array.from(res);
  }
  const fn = { key_slope: t.keySlope, end_slope: t.endSlope, window_weight: t.windowWeight, mix: t.mix,
               Round2: t.Round2, RoundDiv: t.RoundDiv, WrapDiff: t.WrapDiff, TransformSize: t.TransformSize,
               QStep: t.QStep, dof_qp: t.dofQp, CountClass: t.CountClass, CountContext: t.CountContext, LevelClass: t.LevelClass }[name];
  return fn(...args);
});
process.stdout.write(JSON.stringify(out));
