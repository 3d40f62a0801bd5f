// The MBMC player page (informative). The page embeds the stream (base64), any
// table files it references and, optionally, the reference motion; it decodes
// the stream with the TypeScript decoder, runs forward kinematics on both, and
// draws them with three.js. Nothing is fetched: every byte is in the page.
//
// The stream is decoded one random access interval at a time (./intervals.ts):
// the interval of the first frame shown (frame 0, or the frame of a #t=SECONDS
// or #frame=N address) first, then the others in the background; a seek to a
// frame whose interval is not decoded yet decodes that interval, found through
// the index unit, before anything else.

import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { BitstreamError, TableLibrary } from "../index.js";
import { streamFacts, type Facts } from "./facts.js";
import { IntervalDecoder } from "./intervals.js";
import { PosedMotion } from "./posed.js";
import { forwardKinematics, pointParents, streamSkeleton, type SkeletonJoint } from "./skeleton.js";

interface PageData {
  name: string;
  stream: string;            // base64
  tables: string[];          // base64 table files
  reference: null | {
    name: string;
    joints: SkeletonJoint[];
    frames: number;
    dofs: number;
    values: string;          // base64 little-endian float32, frames x DOFs
  };
}

// Colours: decoded bones and reference bones are unlit, so a screenshot shows exactly these.
export const DECODED_COLOUR = 0xff7a00;
export const REFERENCE_COLOUR = 0x1e90ff;

function base64Bytes(text: string): Uint8Array {
  const bin = atob(text);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

function $(id: string): HTMLElement {
  return document.getElementById(id)!;
}

/** Green (no error) to red (errorScale or more). */
function errorColour(error: number, scale: number, out: THREE.Color): THREE.Color {
  const x = Math.min(1, error / scale);
  return out.setHSL((1 - x) * 0.33, 0.9, 0.5);
}

class Figure {
  readonly group = new THREE.Group();
  private readonly bones: THREE.Mesh[] = [];
  readonly joints: THREE.Mesh[] = [];
  private readonly up = new THREE.Vector3(0, 1, 0);

  constructor(readonly parents: number[], radius: number, boneColour: number, jointColour: number | null) {
    const boneGeometry = new THREE.CylinderGeometry(radius, radius, 1, 8);
    const jointGeometry = new THREE.SphereGeometry(radius * 1.9, 12, 8);
    const boneMaterial = new THREE.MeshBasicMaterial({ color: boneColour });
    parents.forEach((p) => {
      if (p >= 0) {
        const bone = new THREE.Mesh(boneGeometry, boneMaterial);
        this.bones.push(bone);
        this.group.add(bone);
      } else {
        this.bones.push(null as unknown as THREE.Mesh);
      }
      const joint = new THREE.Mesh(jointGeometry, new THREE.MeshBasicMaterial({ color: jointColour ?? boneColour }));
      this.joints.push(joint);
      this.group.add(joint);
    });
  }

  pose(positions: Float32Array, frame: number): void {
    const n = this.parents.length;
    const base = frame * n * 3;
    const a = new THREE.Vector3(), b = new THREE.Vector3(), dir = new THREE.Vector3();
    for (let i = 0; i < n; i++) {
      b.set(positions[base + 3 * i], positions[base + 3 * i + 1], positions[base + 3 * i + 2]);
      this.joints[i].position.copy(b);
      const p = this.parents[i];
      if (p < 0) continue;
      a.set(positions[base + 3 * p], positions[base + 3 * p + 1], positions[base + 3 * p + 2]);
      const bone = this.bones[i];
      dir.subVectors(b, a);
      const length = dir.length();
      bone.visible = length > 1e-9;
      if (!bone.visible) continue;
      bone.position.addVectors(a, b).multiplyScalar(0.5);
      bone.quaternion.setFromUnitVectors(this.up, dir.divideScalar(length));
      bone.scale.set(1, length, 1);
    }
  }
}

class Player {
  frame = 0;
  playing = true;
  speed = 1;
  framesShown = 0;        // frames drawn so far (tests read it to see the animation advance)
  allDecoded = false;     // every interval decoded (the facts' error summary waits for it)
  readyMs = 0;
  decodeMs = 0;
  marks: Record<string, number> = {};   // milliseconds since navigation start at each step of start()
  private clock = 0;      // playback position in frames (fractional)
  private last = 0;
  private readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera: THREE.PerspectiveCamera;
  private readonly controls: OrbitControls;
  private readonly decodedFigure: Figure | null;
  private readonly referenceFigure: Figure | null;
  private besideOffset = 0;
  beside: boolean;
  follow = true;          // the camera moves with the decoded root, so a walk stays in view
  private followed = new THREE.Vector3();
  private readonly home: { target: THREE.Vector3; position: THREE.Vector3 };
  private readonly homeRoot: THREE.Vector3;

  readonly decodedPositions: Float32Array | null;
  seekError: string | null = null;   // why the last seek could not be shown
  readonly startFrame: number;       // the first frame shown (0, or the page address's)

  constructor(readonly decoded: IntervalDecoder, readonly posed: PosedMotion, readonly facts: Facts,
              readonly referencePositions: Float32Array | null, readonly parents: number[] | null,
              readonly referenceParents: number[] | null, startFrame: number) {
    this.decodedPositions = posed.positions;
    this.startFrame = startFrame;
    this.frame = startFrame;
    this.clock = startFrame;
    const canvas = $("view") as HTMLCanvasElement;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.scene.background = new THREE.Color(0xf4f4f0);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1e6);
    this.controls = new OrbitControls(this.camera, canvas);
    const decodedPositions = this.decodedPositions;
    const shown = posed.intervalPositions(decoded.intervalOf(startFrame));
    const box = boundingBox([shown, referencePositions]);
    const size = box.isEmpty() ? 1 : Math.max(...box.getSize(new THREE.Vector3()).toArray(), 1e-6);
    const at = startFrame * (parents?.length ?? 0) * 3;
    const height = decodedPositions ? firstFrameHeight(decodedPositions.subarray(at), parents!.length) : size;
    const radius = height / 90;
    this.besideOffset = height * 0.8;
    this.beside = referencePositions !== null;
    this.decodedFigure = parents ? new Figure(parents, radius, DECODED_COLOUR, null) : null;
    this.referenceFigure = referenceParents ? new Figure(referenceParents, radius * 0.7, REFERENCE_COLOUR, REFERENCE_COLOUR) : null;
    if (this.decodedFigure) this.scene.add(this.decodedFigure.group);
    if (this.referenceFigure) this.scene.add(this.referenceFigure.group);
    const centre = box.isEmpty() ? new THREE.Vector3() : box.getCenter(new THREE.Vector3());
    const floor = box.isEmpty() ? 0 : box.min.y;
    const grid = new THREE.GridHelper(Math.max(size, height) * 3, 30, 0xc8c8c0, 0xdcdcd4);
    grid.position.set(centre.x, floor, centre.z);
    this.scene.add(grid);
    // The camera looks at the decoded root of frame 0 (or the clip's centre without a skeleton),
    // from a distance that frames one figure, with the reference beside it.
    const root = decodedPositions ? new THREE.Vector3(decodedPositions[at], decodedPositions[at + 1], decodedPositions[at + 2]) : centre;
    const target = new THREE.Vector3(root.x + (this.beside ? this.besideOffset / 2 : 0), floor + height * 0.5, root.z);
    this.followed.copy(root);
    this.homeRoot = root.clone();
    const distance = height * 2.6;
    this.home = { target, position: target.clone().add(new THREE.Vector3(distance * 0.3, height * 0.15, distance)) };
    // Size the canvas before the one draw of construction: each draw renders, and the
    // first render compiles the shaders, the costliest step before the first pose.
    this.resize(false);
    this.resetCamera();
    window.addEventListener("resize", () => this.resize());
  }

  resetCamera(): void {
    this.controls.target.copy(this.home.target);
    this.camera.position.copy(this.home.position);
    this.followed.copy(this.homeRoot);
    this.controls.update();
    this.follow = true;
    this.draw();
  }

  private followRoot(): void {
    // Move camera and target by the root's horizontal motion since the last frame drawn.
    if (!this.follow || !this.decodedPositions || !this.parents) return;
    const o = this.frame * this.parents.length * 3;
    const dx = this.decodedPositions[o] - this.followed.x, dz = this.decodedPositions[o + 2] - this.followed.z;
    this.followed.set(this.decodedPositions[o], this.decodedPositions[o + 1], this.decodedPositions[o + 2]);
    this.controls.target.x += dx; this.controls.target.z += dz;
    this.camera.position.x += dx; this.camera.position.z += dz;
  }

  resize(redraw = true): void {
    const canvas = this.renderer.domElement;
    const w = canvas.clientWidth || 800, h = canvas.clientHeight || 500;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    if (redraw) this.draw();
  }

  setFrame(frame: number): void {
    const f = Math.max(0, Math.min(this.decoded.frames - 1, Math.round(frame)));
    if (!this.show(f)) return;
    this.frame = f;
    this.clock = this.frame;
    this.draw();
  }

  /** Decode (through the index) and pose the interval of frame f if need be; false when it cannot be. */
  show(f: number): boolean {
    try {
      const i = this.decoded.ensure(f, "seek");
      if (i !== null) this.posed.fill(i);
      return true;
    } catch (exc) {
      this.playing = false;
      this.seekError = exc instanceof BitstreamError ? exc.describe() : String(exc);
      $("status").textContent = `cannot decode frame ${f}: ${this.seekError}`;
      return false;
    }
  }

  toggleBeside(): void {
    this.beside = !this.beside;
    this.draw();
  }

  toggleFollow(): void {
    this.follow = !this.follow;
  }

  tick(now: number): void {
    const dt = this.last ? (now - this.last) / 1000 : 0;
    this.last = now;
    if (this.playing && this.decoded.frames > 1) {
      this.clock = (this.clock + dt * this.facts.frameRate * this.speed) % this.decoded.frames;
      const f = Math.floor(this.clock);
      if (f !== this.frame && this.show(f)) {
        this.frame = f;
        this.draw();
      }
    }
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  }

  draw(): void {
    const f = this.frame;
    this.followRoot();
    const colour = new THREE.Color();
    if (this.decodedFigure && this.decodedPositions) {
      this.decodedFigure.pose(this.decodedPositions, f);
      const n = this.parents!.length;
      this.decodedFigure.joints.forEach((joint, i) => {
        const material = joint.material as THREE.MeshBasicMaterial;
        const errors = this.posed.jointErrors;
        if (errors) errorColour(errors[f * n + i], this.posed.errorScale, material.color);
        else material.color.setHex(DECODED_COLOUR);
      });
    }
    if (this.referenceFigure && this.referencePositions) {
      const rf = Math.min(f, this.referencePositions.length / (3 * this.referenceParents!.length) - 1);
      this.referenceFigure.pose(this.referencePositions, rf);
      this.referenceFigure.group.position.x = this.beside ? this.besideOffset : 0;
    }
    this.renderer.render(this.scene, this.camera);
    this.framesShown++;
    updateTimeline(this, colour);
  }
}

/** The box around every point of every frame of the given motions. */
function boundingBox(motions: (Float32Array | null)[]): THREE.Box3 {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const p of motions) {
    if (!p) continue;
    for (let i = 0; i < p.length; i += 3) {
      for (let a = 0; a < 3; a++) {
        if (p[i + a] < lo[a]) lo[a] = p[i + a];
        if (p[i + a] > hi[a]) hi[a] = p[i + a];
      }
    }
  }
  return lo[0] > hi[0] ? new THREE.Box3() : new THREE.Box3(new THREE.Vector3(...lo), new THREE.Vector3(...hi));
}

function firstFrameHeight(positions: Float32Array, points: number): number {
  let lo = Infinity, hi = -Infinity;
  for (let i = 0; i < points; i++) {
    lo = Math.min(lo, positions[3 * i + 1]);
    hi = Math.max(hi, positions[3 * i + 1]);
  }
  return hi > lo ? hi - lo : 1;
}

function updateTimeline(player: Player, _c: THREE.Color): void {
  const scrub = $("scrub") as HTMLInputElement;
  scrub.value = String(player.frame);
  const rate = player.facts.frameRate;
  $("time").textContent = `frame ${player.frame + 1} / ${player.decoded.frames} · ${(player.frame / rate).toFixed(2)} s`;
  const err = player.posed.frameErrors;
  $("frame-error").textContent = err ? `mean joint error ${err[player.frame].toPrecision(3)} ${player.decoded.header.lengthUnit}` : "";
  drawStrip(player);
  document.body.dataset.frame = String(player.frame);
}

function drawStrip(player: Player): void {
  const canvas = $("strip") as HTMLCanvasElement;
  const w = (canvas.width = canvas.clientWidth || 800);
  const h = (canvas.height = canvas.clientHeight || 40);
  const ctx = canvas.getContext("2d")!;
  ctx.fillStyle = "#fafaf7";
  ctx.fillRect(0, 0, w, h);
  const n = player.decoded.frames;
  const err = player.posed.frameErrors;
  if (err) {
    let max = 0;
    for (const e of err) max = Math.max(max, e);
    const colour = new THREE.Color();
    for (let x = 0; x < w; x++) {
      const f0 = Math.floor((x * n) / w), f1 = Math.max(f0 + 1, Math.floor(((x + 1) * n) / w));
      let e = 0;
      for (let f = f0; f < f1 && f < n; f++) e = Math.max(e, err[f]);
      errorColour(e, player.posed.errorScale, colour);
      ctx.fillStyle = `#${colour.getHexString()}`;
      const bar = max > 0 ? Math.max(1, (e / max) * (h - 2)) : 1;
      ctx.fillRect(x, h - bar, 1, bar);
    }
  } else {
    ctx.fillStyle = "#888";
    ctx.font = "12px sans-serif";
    ctx.fillText("no reference: make the page with --reference CLIP.bvh to see the error over time", 6, h / 2 + 4);
  }
  const cx = n > 1 ? (player.frame / (n - 1)) * (w - 1) : 0;
  ctx.fillStyle = "#000";
  ctx.fillRect(Math.round(cx), 0, 2, h);
}

function showFacts(facts: Facts, name: string, referenceName: string | null): void {
  const rows: [string, string][] = [
    ["stream", name],
    ["duration", `${facts.duration.toFixed(2)} s (${facts.frames} frames at ${facts.frameRate.toFixed(3).replace(/\.?0+$/, "")} Hz)`],
    ["DOFs", String(facts.dofs)],
    ["size", `${facts.bytes} bytes`],
    ["rate, whole stream", `${facts.kbpsWhole.toFixed(2)} kbit/s`],
    ["rate, segment payload", `${facts.kbpsPayload.toFixed(2)} kbit/s`],
    ["rate, tables in stream", `${facts.kbpsTables.toFixed(2)} kbit/s`],
    ["profile", facts.profile],
    ["level", String(facts.level)],
    ["groups", facts.groups.map((g) => `${g.name}: ${g.mode} (${g.dofs} DOFs)`).join("\n")],
    ["units", Object.entries(facts.units).map(([k, v]) => `${k} ×${v}`).join("\n")],
  ];
  if (facts.referencedTableBytes) rows.push(["referenced table files", `${facts.referencedTableBytes} bytes`]);
  if (referenceName) rows.push(["reference", referenceName]);
  addFactRows(rows);
}

/** The error summary row, once every frame is decoded. */
function showErrorSummary(frameErrors: Float32Array | null, unit: string): void {
  if (!frameErrors) return;
  let sum = 0, max = 0;
  for (const e of frameErrors) { sum += e; max = Math.max(max, e); }
  addFactRows([["mean joint error", `${(sum / frameErrors.length).toPrecision(3)} ${unit} (worst frame ${max.toPrecision(3)})`]]);
}

function addFactRows(rows: [string, string][]): void {
  const table = $("facts");
  for (const [k, v] of rows) {
    const tr = document.createElement("tr");
    const th = document.createElement("th");
    th.textContent = k;
    const td = document.createElement("td");
    td.textContent = v;
    tr.append(th, td);
    table.append(tr);
  }
}

/** The frame a #t=SECONDS or #frame=N address asks for (1-based frames as the time line shows them), or 0. */
function addressedFrame(frameRate: number, frames: number): number {
  const m = /^#(t|frame)=([0-9.]+)$/.exec(location.hash);
  if (!m || !Number.isFinite(Number(m[2]))) return 0;
  const f = m[1] === "t" ? Math.round(Number(m[2]) * frameRate) : Math.round(Number(m[2])) - 1;
  return Math.max(0, Math.min(frames - 1, f));
}

function start(): void {
  const marks: Record<string, number> = { start: performance.now() };
  const data = JSON.parse($("mbmc-data").textContent!) as PageData;
  const stream = base64Bytes(data.stream);
  const tableFiles = data.tables.map(base64Bytes);
  const t0 = performance.now();
  let motion: IntervalDecoder;
  let first = 0;
  try {
    const library = new TableLibrary();
    for (const file of tableFiles) library.addFile(file);
    motion = new IntervalDecoder(stream, library);
    first = addressedFrame(motion.header.frameRateNum / motion.header.frameRateDen, motion.frames);
    motion.ensure(first, "first");
  } catch (exc) {
    $("status").textContent = exc instanceof BitstreamError ? `cannot decode: ${exc.describe()}` : `cannot decode: ${exc}`;
    (window as any).mbmcPlayer = { error: String(exc) };
    return;
  }
  const decodeMs = performance.now() - t0;
  marks.decoded = performance.now();
  const facts = streamFacts(motion, stream.length, tableFiles.reduce((n, t) => n + t.length, 0));
  const joints = streamSkeleton(motion.header) ?? data.reference?.joints ?? null;
  const parents = joints ? pointParents(joints) : null;
  let referencePositions: Float32Array | null = null, referenceParents: number[] | null = null;
  if (data.reference) {
    const ref = data.reference;
    const bytes = base64Bytes(ref.values);
    const values = new Float64Array(new Float32Array(bytes.buffer, bytes.byteOffset, bytes.length / 4));
    referenceParents = pointParents(ref.joints);
    referencePositions = forwardKinematics(ref.joints, values, ref.frames, ref.dofs);
  }
  const compared = parents !== null && referenceParents !== null && referenceParents.length === parents.length;
  const posed = new PosedMotion(motion, joints, parents?.length ?? 0, compared ? referencePositions : null,
                                data.reference?.frames ?? 0);
  posed.fill(motion.intervalOf(first));
  marks.kinematics = performance.now();
  if (!joints) $("status").textContent = "The stream has no skeleton: nothing to draw (the facts are below).";
  else $("status").textContent = `decoded frames ${motion.range(motion.intervalOf(first)).map((f) => f + 1).join("-")} `
    + `in ${decodeMs.toFixed(1)} ms by the in-page TypeScript decoder; ${motion.points.length} random access interval(s)`;
  const player = new Player(motion, posed, facts, referencePositions, parents, referenceParents, first);
  // Milliseconds from the start of navigation to the first pose drawn (read by tools/bench_web_decoder.py).
  player.readyMs = performance.now();
  player.decodeMs = decodeMs;
  player.marks = { ...marks, player: player.readyMs };
  (window as any).mbmcPlayer = player;
  wireControls(player);
  const loop = (now: number) => {
    player.tick(now);
    requestAnimationFrame(loop);
  };
  requestAnimationFrame(loop);
  showFacts(facts, data.name, data.reference?.name ?? null);
  decodeInBackground(player, () => showErrorSummary(posed.frameErrors, motion.header.lengthUnit));
}

/** Decode the intervals not shown yet, one per task so that drawing goes on; then `done`. */
function decodeInBackground(player: Player, done: () => void): void {
  const next = () => {
    let i: number | null;
    try {
      i = player.decoded.decodeNext(player.frame);
    } catch (exc) {
      $("status").textContent = `cannot decode the whole stream: ${exc instanceof BitstreamError ? exc.describe() : exc}`;
      return;
    }
    if (i === null) {
      player.allDecoded = true;
      done();
      player.draw();
      return;
    }
    player.posed.fill(i);
    setTimeout(next, 0);
  };
  setTimeout(next, 0);
}

const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 4];

function wireControls(player: Player): void {
  const scrub = $("scrub") as HTMLInputElement;
  scrub.max = String(Math.max(0, player.decoded.frames - 1));
  const play = $("play") as HTMLButtonElement;
  const speed = $("speed") as HTMLSelectElement;
  for (const s of SPEEDS) speed.append(new Option(`${s}×`, String(s), s === 1, s === 1));
  const syncPlay = () => { play.textContent = player.playing ? "❚❚ pause" : "▶ play"; };
  const setPlaying = (on: boolean) => { player.playing = on; syncPlay(); };
  const step = (n: number) => { setPlaying(false); player.setFrame(player.frame + n); };
  const setSpeed = (s: number) => { player.speed = s; speed.value = String(s); };
  play.onclick = () => setPlaying(!player.playing);
  $("prev").onclick = () => step(-1);
  $("next").onclick = () => step(1);
  $("reset").onclick = () => player.resetCamera();
  $("beside").onclick = () => player.toggleBeside();
  speed.onchange = () => setSpeed(Number(speed.value));
  scrub.oninput = () => { setPlaying(false); player.setFrame(Number(scrub.value)); };
  const strip = $("strip");
  strip.onclick = (ev) => {
    const rect = strip.getBoundingClientRect();
    setPlaying(false);
    player.setFrame(((ev.clientX - rect.left) / rect.width) * (player.decoded.frames - 1));
  };
  window.addEventListener("keydown", (ev) => {
    if (ev.target instanceof HTMLSelectElement) return;
    const i = SPEEDS.indexOf(player.speed);
    switch (ev.key) {
      case " ": case "k": setPlaying(!player.playing); break;
      case "ArrowLeft": case ",": step(ev.shiftKey ? -10 : -1); break;
      case "ArrowRight": case ".": step(ev.shiftKey ? 10 : 1); break;
      case "Home": step(-player.frame); break;
      case "End": step(player.decoded.frames - 1 - player.frame); break;
      case "[": case "-": setSpeed(SPEEDS[Math.max(0, i - 1)]); break;
      case "]": case "+": case "=": setSpeed(SPEEDS[Math.min(SPEEDS.length - 1, i + 1)]); break;
      case "r": player.resetCamera(); break;
      case "b": player.toggleBeside(); break;
      case "f": player.toggleFollow(); break;
      default: return;
    }
    ev.preventDefault();
  });
  syncPlay();
}

if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
else start();
