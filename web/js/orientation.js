// Orientation aids drawn by the client over the live image: the simulated box's outline (its 12
// edges, in the projection the renderer uses: src/core/camera.h, docs/SCENE.md) and an axes triad
// (x red, y green, z blue) in a corner that turns with the camera. Both come from the camera of the
// scene the simulation echoes (SceneState) and the box it introduced itself with (Simulation.area),
// so they cost a few lines on a canvas, no frame. The pure parts are exported for the unit test.

import { dot, frame, sub } from "./camera.js";

/** The 8 corners of area = [min_x, min_y, min_z, max_x, max_y, max_z]: bit 0 picks x, bit 1 y, bit 2 z. */
export function boxCorners(area) {
  const corners = [];
  for (let i = 0; i < 8; ++i) corners.push([i & 1 ? area[3] : area[0], i & 2 ? area[4] : area[1], i & 4 ? area[5] : area[2]]);
  return corners;
}

// The 12 edges as pairs of corner indices: the corners that differ in one bit.
export const BOX_EDGES = Object.freeze(
  [0, 1, 2, 3, 4, 5, 6, 7].flatMap((i) => [1, 2, 4].filter((bit) => !(i & bit)).map((bit) => Object.freeze([i, i | bit]))));

// The 6 faces: [axis, side (0 low, 1 high)]; an edge lies on the two faces of the axes it does not run along.
const edgeAxis = ([i, j]) => [1, 2, 4].indexOf(i ^ j);

/**
 * The renderer's projection (camera_ray in src/core/camera.h, inverted): world point → continuous
 * image coordinates (u, v) of a width × height image, u to the right, v down, pixel (px, py)
 * covering [px, px + 1) × [py, py + 1), and the depth along the view direction. camera: the scene's
 * {position, focus, up, fov_y_deg, projection, ortho_height}.
 */
export function projector(camera, width, height) {
  const f = frame(camera);
  const aspect = width / height;
  const ortho = camera.projection === "orthographic";
  const tanHalf = Math.tan(((camera.fov_y_deg ?? 45) * Math.PI) / 360);
  const halfHeight = 0.5 * (camera.ortho_height ?? 1);
  return {
    frame: f,
    orthographic: ortho,
    depth: (p) => dot(sub(p, camera.position), f.forward),
    project(p) {
      const d = sub(p, camera.position);
      const depth = dot(d, f.forward);
      const scale = ortho ? halfHeight : depth * tanHalf;
      const sx = dot(d, f.right) / (scale * aspect), sy = dot(d, f.up) / scale;
      return { u: ((sx + 1) * width) / 2, v: ((1 - sy) * height) / 2, depth };
    },
  };
}

const lerp3 = (a, b, t) => [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t];

/**
 * The box's edges on the image: [{a: {u, v}, b: {u, v}, hidden}] in image coordinates, each edge cut
 * at a near plane in front of a perspective camera (the part behind it has no picture). `hidden`: both
 * faces the edge bounds face away from the camera, so the volume lies in front of it.
 */
export function projectBox(camera, area, width, height) {
  const p = projector(camera, width, height);
  const corners = boxCorners(area);
  const size = [area[3] - area[0], area[4] - area[1], area[5] - area[2]];
  const near = 1e-4 * Math.hypot(...size);
  // A face looks at the camera when the camera lies on its outer side (perspective), or when the
  // view direction enters it (orthographic).
  const faces = [0, 1, 2].map((axis) => [0, 1].map((side) => {
    const outward = side ? 1 : -1;
    if (p.orthographic) return p.frame.forward[axis] * outward < 0;
    const plane = side ? area[axis + 3] : area[axis];
    return (camera.position[axis] - plane) * outward > 0;
  }));
  const out = [];
  for (const edge of BOX_EDGES) {
    let a = corners[edge[0]], b = corners[edge[1]];
    if (!p.orthographic) {
      const da = p.depth(a), db = p.depth(b);
      if (da < near && db < near) continue;
      if (da < near) a = lerp3(a, b, (near - da) / (db - da));
      else if (db < near) b = lerp3(b, a, (near - db) / (da - db));
    }
    const along = edgeAxis(edge);
    const bounding = [0, 1, 2].filter((axis) => axis !== along).map((axis) => faces[axis][(edge[0] >> axis) & 1]);
    const pa = p.project(a), pb = p.project(b);
    out.push({ a: { u: pa.u, v: pa.v }, b: { u: pb.u, v: pb.v }, hidden: !bounding[0] && !bounding[1] });
  }
  return out;
}

export const AXIS_COLOURS = Object.freeze(["#ff5a52", "#4fd468", "#5a9bff"]);

/**
 * The triad: for the x, y and z axes, their direction on the screen {dx, dy} (unit = the whole
 * axis seen side on; dy down) and how far they point away from the viewer (depth, -1 … 1), drawn
 * farthest first so that the nearer axes cover them.
 */
export function triadAxes(camera) {
  const f = frame(camera);
  return [0, 1, 2]
    .map((axis) => {
      const e = [0, 0, 0];
      e[axis] = 1;
      return { axis, label: "xyz"[axis], colour: AXIS_COLOURS[axis], dx: dot(e, f.right), dy: -dot(e, f.up), depth: dot(e, f.forward) };
    })
    .sort((a, b) => b.depth - a.depth);
}

/** Where the frame's image lies in a box of boxW × boxH (the canvas' object-fit: contain). */
export function letterbox(imageW, imageH, boxW, boxH) {
  const s = Math.min(boxW / imageW, boxH / imageH);
  return { scale: s, x: (boxW - imageW * s) / 2, y: (boxH - imageH * s) / 2 };
}

const OUTLINE = "rgba(255, 255, 255, 0.8)", OUTLINE_HIDDEN = "rgba(255, 255, 255, 0.45)", HALO = "rgba(0, 0, 0, 0.55)";

/** Sizes a canvas' pixels to its CSS box at the display's resolution; returns the device pixel ratio. */
function fitCanvas(canvas) {
  const ratio = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * ratio)), h = Math.max(1, Math.round(canvas.clientHeight * ratio));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  return ratio;
}

/**
 * The outline canvas (over the whole viewport) and the triad canvas. draw(view) with view =
 * {camera, area, frameW, frameH (the frame's size: its aspect is the projection's), imageW, imageH
 * (the image canvas' pixels, letterboxed in the viewport)}, or null for nothing to draw.
 */
export class Orientation {
  constructor(outlineCanvas, triadCanvas) {
    this.outline = outlineCanvas;
    this.triad = triadCanvas;
    this.showOutline = true;
    this.view = null;
    this.drawn = null;  // what the outline canvas shows, for tests: {edges (CSS px), ratio}
  }

  setOutlineEnabled(on) {
    this.showOutline = on;
    this.outline.hidden = !on;
    this.draw(this.view);
  }

  draw(view) {
    this.view = view;
    this.drawOutline(view);
    this.drawTriad(view?.camera ?? null);
  }

  drawOutline(view) {
    const canvas = this.outline;
    const ratio = fitCanvas(canvas);
    const ctx = canvas.getContext("2d");
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    this.drawn = null;
    if (!this.showOutline || !view?.camera || !view.area) return;
    const edges = projectBox(view.camera, view.area, view.frameW, view.frameH);
    // Image coordinates of the frame → CSS pixels of the viewport (the image canvas is letterboxed;
    // a preview frame has fewer pixels than the canvas, which scales it up).
    const box = letterbox(view.imageW, view.imageH, canvas.clientWidth, canvas.clientHeight);
    const sx = (box.scale * view.imageW) / view.frameW, sy = (box.scale * view.imageH) / view.frameH;
    const css = edges.map((e) => ({
      a: [box.x + e.a.u * sx, box.y + e.a.v * sy], b: [box.x + e.b.u * sx, box.y + e.b.v * sy], hidden: e.hidden }));
    ctx.save();
    ctx.scale(ratio, ratio);
    ctx.lineCap = "round";
    for (const pass of ["halo", "line"]) {
      for (const e of css) {
        ctx.beginPath();
        ctx.moveTo(...e.a);
        ctx.lineTo(...e.b);
        ctx.setLineDash(e.hidden ? [5, 4] : []);
        ctx.lineWidth = pass === "halo" ? 3 : 1.25;
        ctx.strokeStyle = pass === "halo" ? HALO : e.hidden ? OUTLINE_HIDDEN : OUTLINE;
        ctx.stroke();
      }
    }
    ctx.restore();
    this.drawn = { edges: css, ratio };
  }

  drawTriad(camera) {
    const canvas = this.triad;
    canvas.hidden = !camera;  // first: a hidden canvas has no size to fit
    const ratio = fitCanvas(canvas);
    const ctx = canvas.getContext("2d");
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    if (!camera) return;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    const c = [w / 2, h / 2], reach = Math.min(w, h) / 2 - 13;
    ctx.save();
    ctx.scale(ratio, ratio);
    ctx.font = "600 12px system-ui, sans-serif";
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    ctx.lineCap = "round";
    for (const a of triadAxes(camera)) {
      const tip = [c[0] + a.dx * reach, c[1] + a.dy * reach];
      ctx.beginPath();
      ctx.moveTo(...c);
      ctx.lineTo(...tip);
      ctx.lineWidth = 4;
      ctx.strokeStyle = HALO;
      ctx.stroke();
      ctx.lineWidth = 2.5;
      ctx.strokeStyle = a.colour;
      ctx.stroke();
      // The label just past the tip; an axis pointing at the viewer keeps it beside the centre.
      const len = Math.hypot(a.dx, a.dy);
      const [ux, uy] = len > 0.15 ? [a.dx / len, a.dy / len] : [0.7, -0.7];
      const at = [tip[0] + ux * 8, tip[1] + uy * 8];
      ctx.fillStyle = HALO;
      ctx.fillText(a.label, at[0] + 1, at[1] + 1);
      ctx.fillStyle = a.colour;
      ctx.fillText(a.label, ...at);
    }
    ctx.restore();
  }
}
