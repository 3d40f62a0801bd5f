// The decoder's arithmetic functions by clause, for the tests that compare them
// with the reference decoder at the edges of their ranges (tests/test_web_decoder.py).
// Not part of the public API.

export { keySlope, endSlope, hermiteSegment } from "./decoder/posture.js";
export { windowWeight, mix } from "./decoder/window.js";
export { warpSample } from "./decoder/gesture.js";
export { inverseDct } from "./decoder/hybrid.js";
export { Round2, RoundDiv, WrapDiff, Mod, CeilLog2 } from "./conventions.js";
export { History, transformSegment, TransformSize, QStep, dofQp, CountClass, CountContext, LevelClass } from "./decoder/transform.js";
