// The transfer-function editor of one source (thesis §6; docs/SCENE.md, "Transfer functions"): a colour scale (a
// named colormap, or a ParaView preset file), and the opacity drawn as a curve over the colour bar, in
// front of the histogram of the frame's values (its header's ranges[i].histogram, log scale). The
// curve is edited by its control points (a click adds one, a drag moves it, a double-click or Delete
// removes it; opacity.js keeps them valid); three sliders set the thesis's erf curve
// A(x) = clamp(erf(s·(x − ox))·oy + oy, 0, 1) instead, as a preset. Emits SceneUpdate transfer
// functions such as {"colormap": NAME, "reverse": bool, "opacity": {"points": [[x, a], ...]}} or
// {..., "opacity": {"erf": {"slope", "offset_x", "offset_y"}}}; the colours are kept when the opacity
// changes and the opacity when the colours do.

import { COLORMAP_NAMES, COLORMAP_LABELS, colormapColor, pointsColor, isColormapName } from "./colormaps.js";
import { Guard, Throttle } from "./guard.js";
import { MAX_POINTS, editablePoints, insertPoint, movePoint, opacityDocument, pickPoint, removePoint, simplify, validPoints } from "./opacity.js";

export const ERF_DEFAULT = Object.freeze({ slope: 5, offset_x: 0.5, offset_y: 0.5 });

/** erf: its Maclaurin series below 0.5, Abramowitz and Stegun 7.1.26 (error under 1.5e-7) above. */
export function erf(x) {
  const sign = x < 0 ? -1 : 1;
  const a = Math.abs(x);
  if (a < 0.5) {
    // Maclaurin series: accurate where the rational form is weakest.
    const x2 = a * a;
    let term = a, sum = a;
    for (let n = 1; n < 12; ++n) {
      term *= -x2 / n;
      sum += term / (2 * n + 1);
    }
    return sign * (2 / Math.sqrt(Math.PI)) * sum;
  }
  const t = 1 / (1 + 0.3275911 * a);
  const y = 1 - ((((1.061405429 * t - 1.453152027) * t + 1.421413741) * t - 0.284496736) * t + 0.254829592) * t * Math.exp(-a * a);
  return sign * y;
}

export function erfOpacity(p, x) {
  return Math.min(1, Math.max(0, erf(p.slope * (x - p.offset_x)) * p.offset_y + p.offset_y));
}

function linear(points, x) {
  if (x <= points[0][0]) return points[0][1];
  for (let i = 1; i < points.length; ++i)
    if (x <= points[i][0]) {
      const [x0, a0] = points[i - 1], [x1, a1] = points[i];
      return x1 > x0 ? a0 + ((a1 - a0) * (x - x0)) / (x1 - x0) : a1;
    }
  return points[points.length - 1][1];
}

/** Colour points [[x, r, g, b], ...] of a ParaView preset's RGBPoints, rescaled to [0, 1]; or null. */
function paraviewPoints(preset) {
  const p = Array.isArray(preset) ? preset[0] : preset;
  const rgb = p && Array.isArray(p.RGBPoints) ? p.RGBPoints : null;
  if (!rgb || rgb.length < 8 || rgb.length % 4 !== 0 || !rgb.every(Number.isFinite)) return null;
  const x0 = rgb[0], x1 = rgb[rgb.length - 4];
  const points = [];
  for (let i = 0; i < rgb.length; i += 4) points.push([x1 > x0 ? Math.min(1, Math.max(0, (rgb[i] - x0) / (x1 - x0))) : 0, rgb[i + 1], rgb[i + 2], rgb[i + 3]]);
  return points;
}

/**
 * The opacity points [[x, a], ...] of a preset's Points [x, a, midpoint, sharpness, ...], rescaled
 * like its colours (by the first and last RGBPoints x; they may reach beyond [0, 1], where their
 * ends hold, as the renderer evaluates them); or null.
 */
function paraviewOpacity(preset) {
  const p = Array.isArray(preset) ? preset[0] : preset;
  const rgb = p?.RGBPoints, o = p?.Points;
  if (!Array.isArray(rgb) || rgb.length < 8 || !Array.isArray(o) || o.length < 8 || o.length % 4 !== 0 || !o.every(Number.isFinite)) return null;
  const x0 = rgb[0], x1 = rgb[rgb.length - 4];
  if (!(x1 > x0)) return null;
  const points = [];
  for (let i = 0; i < o.length; i += 4) points.push([(o[i] - x0) / (x1 - x0), o[i + 1]]);
  return points;
}

const PRESET_LIMIT = 4096;  // points of RGBPoints and of Points (docs/SCENE.md)

/**
 * A ParaView colormap preset as ParaView exports it (an object, or an array whose first element is
 * used), checked by the scene's rules (docs/SCENE.md): {ok: true, preset: {Name?, RGBPoints,
 * Points?}} with only the keys the renderer reads, or {ok: false, error}.
 */
export function parsePreset(doc) {
  const p = Array.isArray(doc) ? doc[0] : doc;
  if (!p || typeof p !== "object" || Array.isArray(p)) return { ok: false, error: "not a ParaView preset (an object with RGBPoints)" };
  const flat = (key, what, checkValue) => {
    const v = p[key];
    if (!Array.isArray(v) || v.length % 4 !== 0 || v.length < 8 || v.length > 4 * PRESET_LIMIT)
      return `${key} must be a flat list ${what} of 2 to ${PRESET_LIMIT} points`;
    for (let i = 0; i < v.length; ++i) if (!Number.isFinite(v[i])) return `${key}[${i}] is not a number`;
    for (let i = 4; i < v.length; i += 4) if (v[i] < v[i - 4]) return `${key}[${i}]: x must not decrease`;
    for (let i = 0; i < v.length; i += 4) {
      const bad = checkValue(v, i);
      if (bad) return bad;
    }
    return null;
  };
  if (p.RGBPoints === undefined) return { ok: false, error: "no RGBPoints: not a colormap preset" };
  const unit = (v) => v >= 0 && v <= 1;
  const rgbError = flat("RGBPoints", "[x, r, g, b, ...]", (v, i) =>
    [1, 2, 3].every((c) => unit(v[i + c])) ? null : `RGBPoints[${i + 1}…${i + 3}]: colours must be in [0, 1]`);
  if (rgbError) return { ok: false, error: rgbError };
  if (!(p.RGBPoints[p.RGBPoints.length - 4] > p.RGBPoints[0])) return { ok: false, error: "RGBPoints: the first and last x must differ" };
  const preset = { RGBPoints: [...p.RGBPoints] };
  if (typeof p.Name === "string" && p.Name) preset.Name = p.Name.slice(0, 128);
  if (p.Points !== undefined) {
    const error = flat("Points", "[x, opacity, midpoint, sharpness, ...]", (v, i) => (unit(v[i + 1]) ? null : `Points[${i + 1}]: opacity must be in [0, 1]`));
    if (error) return { ok: false, error };
    preset.Points = [...p.Points];
  }
  return { ok: true, preset };
}

/**
 * What the editor understands of a transfer-function document:
 * {colour: {kind: "colormap", name} | {kind: "points", points} | null, reverse, opacity: {kind, ...}}.
 */
export function describe(tf) {
  const out = { colour: null, reverse: !!tf?.reverse, opacity: { kind: "erf", erf: { ...ERF_DEFAULT } } };
  if (!tf || typeof tf !== "object") return out;
  if (Array.isArray(tf.table)) {
    const n = tf.table.length;
    out.colour = { kind: "points", label: "custom table", points: tf.table.map((e, i) => [i / (n - 1), e[0], e[1], e[2]]) };
    out.opacity = { kind: "points", points: tf.table.map((e, i) => [i / (n - 1), e[3]]) };
    out.reverse = false;
    return out;
  }
  if (isColormapName(tf.colormap)) out.colour = { kind: "colormap", name: tf.colormap };
  else if (Array.isArray(tf.points)) out.colour = { kind: "points", label: "custom points", points: tf.points };
  else if (tf.paraview !== undefined) {
    const points = paraviewPoints(tf.paraview);
    const name = (Array.isArray(tf.paraview) ? tf.paraview[0] : tf.paraview)?.Name;
    if (points) out.colour = { kind: "points", label: typeof name === "string" && name ? `ParaView: ${name.slice(0, 40)}` : "ParaView preset", points };
    // The preset's own Points give the opacity unless an explicit "opacity" is there (it wins).
    const opacity = tf.opacity === undefined ? paraviewOpacity(tf.paraview) : null;
    if (opacity) out.opacity = { kind: "points", points: opacity };
  }
  const o = tf.opacity;
  if (typeof o === "number") out.opacity = { kind: "constant", value: o };
  else if (o && typeof o === "object" && Array.isArray(o.points)) out.opacity = { kind: "points", points: o.points };
  else if (o && typeof o === "object" && o.erf && typeof o.erf === "object") out.opacity = { kind: "erf", erf: { ...ERF_DEFAULT, ...o.erf } };
  return out;
}

export function opacityAt(d, x) {
  const o = d.opacity;
  if (o.kind === "constant") return Math.min(1, Math.max(0, o.value));
  if (o.kind === "points") return Math.min(1, Math.max(0, linear(o.points, x)));
  return erfOpacity(o.erf, x);
}

export function colourAt(d, x) {
  if (!d.colour) return colormapColor("grayscale", x);
  if (d.colour.kind === "colormap") return colormapColor(d.colour.name, x, d.reverse);
  return pointsColor(d.colour.points, x, d.reverse);
}

// The curve's canvas: the curve area above, the colour bar below; both inset by PAD pixels left and
// right (and the curve by PAD top and bottom) so that the points at x = 0, x = 1, a = 0 and a = 1
// can be seen and grabbed.
export const CURVE_PAD = 5;
export const HISTOGRAM_HEIGHT = 0.85;  // of the curve area, for the fullest bin: the curve's top stays clear
export const HISTOGRAM_TINT = Object.freeze([225, 232, 245, 0.3]);  // light enough over dark and bright colours alike

/** The canvas geometry of the curve: where x, a go and come from, in canvas pixels. */
export function curveGeometry(w, h) {
  const bar = Math.max(4, Math.round(h * 0.14));
  const top = h - bar;  // the curve area is [0, top), the colour bar [top, h)
  const left = CURVE_PAD, width = w - 2 * CURVE_PAD;
  const y0 = CURVE_PAD, height = top - 2 * CURVE_PAD;
  return {
    w, h, bar, top, left, width, y0, height,
    px: (x) => left + x * width,
    py: (a) => y0 + (1 - a) * height,
    x: (px) => (px - left) / width,
    a: (py) => 1 - (py - y0) / height,
  };
}

/**
 * Heights of a histogram's bars as fractions of the curve area: log(1 + count) over log(1 + the
 * largest count), times HISTOGRAM_HEIGHT; [] for none (an older frame) or all zeros.
 */
export function histogramBars(counts) {
  if (!Array.isArray(counts) || counts.length === 0) return [];
  const most = Math.max(...counts);
  if (!(most > 0)) return counts.map(() => 0);
  const scale = Math.log1p(most);
  return counts.map((c) => (HISTOGRAM_HEIGHT * Math.log1p(c)) / scale);
}

/**
 * Draws the colours weighted by the opacity, the histogram (extras.histogram: counts, bin b covering
 * [b/n, (b+1)/n)), the opacity curve, its control points (extras.points, extras.selected) and the
 * full colour scale in the strip below.
 */
export function drawTransferFunction(canvas, d, extras = {}) {
  const ctx = canvas.getContext("2d");
  const g = curveGeometry(canvas.width, canvas.height);
  ctx.clearRect(0, 0, g.w, g.h);
  ctx.fillStyle = "#111";
  ctx.fillRect(0, 0, g.w, g.h);
  for (let px = Math.floor(g.left); px < Math.ceil(g.left + g.width); ++px) {
    const x = Math.min(1, Math.max(0, (px + 0.5 - g.left) / g.width));
    const [r, gr, b] = colourAt(d, x).map((c) => Math.round(255 * c));
    ctx.fillStyle = `rgba(${r},${gr},${b},${opacityAt(d, x)})`;
    ctx.fillRect(px, 0, 1, g.top);
    ctx.fillStyle = `rgb(${r},${gr},${b})`;
    ctx.fillRect(px, g.top, 1, g.bar);
  }
  const bars = histogramBars(extras.histogram);
  if (bars.length) {
    // Behind the curve.
    ctx.fillStyle = `rgba(${HISTOGRAM_TINT.join(", ")})`;
    const bin = g.width / bars.length, bottom = g.top;
    bars.forEach((f, b) => {
      if (f <= 0) return;
      const x0 = Math.round(g.left + b * bin), x1 = Math.round(g.left + (b + 1) * bin);
      const y = Math.round(bottom - f * g.top);
      ctx.fillRect(x0, y, Math.max(1, x1 - x0), bottom - y);
    });
  }
  ctx.beginPath();
  for (let px = 0; px <= g.width; ++px) {
    const y = g.py(opacityAt(d, px / g.width));
    if (px === 0) ctx.moveTo(g.left, y);
    else ctx.lineTo(g.left + px, y);
  }
  ctx.lineWidth = 2;
  ctx.strokeStyle = "#fff";
  ctx.shadowColor = "#000";
  ctx.shadowBlur = 2;
  ctx.stroke();
  ctx.shadowBlur = 0;
  (extras.points ?? []).forEach(([x, a], i) => {
    const on = i === extras.selected;
    ctx.beginPath();
    ctx.arc(g.px(x), g.py(a), on ? 4.5 : 3.5, 0, 2 * Math.PI);
    ctx.fillStyle = on ? "#5fb0ff" : "#fff";
    ctx.fill();
    ctx.lineWidth = 1.5;
    ctx.strokeStyle = "#000";
    ctx.stroke();
  });
}

const SLIDERS = [
  { key: "offset_x", label: "x-offset", min: 0, max: 1, step: 0.005, digits: 3 },
  { key: "slope", label: "slope", min: 0, max: 50, step: 0.1, digits: 1 },
  { key: "offset_y", label: "y-offset", min: 0, max: 1, step: 0.005, digits: 3 },
];

const PICK_RADIUS_CSS = 8;   // how near (CSS pixels) a press must be to grab a point
const KEY_STEP = 0.01, KEY_STEP_LARGE = 0.05;
// The erf curve becomes this few points when it is first edited by hand (within 1.5 % opacity).
const ERF_TOLERANCE = 0.015;

/** The opacity of a description as editable control points (an erf curve or a constant become points). */
export function pointsOf(d) {
  const o = d.opacity;
  if (o.kind === "points") return editablePoints(o.points);
  if (o.kind === "constant") return editablePoints([[0, o.value], [1, o.value]]);
  return simplify((x) => erfOpacity(o.erf, x), ERF_TOLERANCE);
}

let uid = 0;

/**
 * Editor of source `index` ("A" = 0, "B" = 1) built into `root`. onChange(tfDocument) is called,
 * at most once per animation frame, with the transfer function to send; onError(text) says why an
 * imported file was not used.
 */
export class TransferEditor {
  constructor(root, index, onChange, onError = () => {}) {
    this.root = root;
    this.index = index;
    this.onChange = onChange;
    this.onError = onError;
    this.guard = new Guard();
    this.state = describe(null);
    this.state.colour = { kind: "colormap", name: index === 0 ? "red-green" : "temperature" };
    this.throttle = new Throttle((doc) => this.onChange(doc));
    this.enabled = false;
    this.histogram = null;
    this.histogramKey = "";
    this.selected = -1;
    this.drag = null;
    const id = `tf${index}-${++uid}`;
    const letter = "AB"[index];
    root.innerHTML = "";
    root.classList.add("tf-editor");
    root.innerHTML = `
      <div class="tf-title"><span class="tf-letter">${letter}</span> <span class="tf-name">—</span></div>
      <canvas class="tf-mini" width="296" height="22" role="img" aria-label="Transfer function ${letter}: colour scale and opacity curve"></canvas>
      <canvas class="tf-curve full" width="296" height="100" tabindex="0" role="img"
        aria-label="Transfer function ${letter}: the opacity curve over the colour scale and the histogram of the values. Click to add a point, drag to move it, double-click or Delete to remove it; with the focus: PageUp/PageDown choose a point, arrows move it, Insert adds one."></canvas>
      <div class="tf-row full">
        <label for="${id}-map">Colour scale</label>
        <select id="${id}-map" class="tf-map"></select>
        <label class="check"><input type="checkbox" class="tf-reverse"> reverse</label>
      </div>
      <div class="tf-row full">
        <button type="button" class="tf-import steer-control" title="Use the colours (and the opacity, when it has Points) of a ParaView colormap preset (.json)">ParaView preset…</button>
        <input type="file" class="tf-import-file steer-control" accept=".json,application/json" hidden>
        <span class="tf-points small"></span>
      </div>
      <details class="tf-erf full">
        <summary>erf preset</summary>
        <div class="tf-sliders"></div>
      </details>
      <div class="tf-note full" hidden></div>`;
    this.nameEl = root.querySelector(".tf-name");
    this.canvas = root.querySelector(".tf-curve");
    this.mini = root.querySelector(".tf-mini");  // the folded panel's read-out: the curve alone
    this.select = root.querySelector(".tf-map");
    this.reverse = root.querySelector(".tf-reverse");
    this.importButton = root.querySelector(".tf-import");
    this.importFile = root.querySelector(".tf-import-file");
    this.pointsInfo = root.querySelector(".tf-points");
    this.note = root.querySelector(".tf-note");
    this.custom = document.createElement("option");
    this.custom.value = "";
    this.custom.disabled = true;
    this.custom.hidden = true;
    this.select.append(this.custom);
    for (const name of COLORMAP_NAMES) this.select.append(new Option(COLORMAP_LABELS[name], name));
    this.inputs = {};
    this.outputs = {};
    const box = root.querySelector(".tf-sliders");
    for (const s of SLIDERS) {
      const row = document.createElement("div");
      row.className = "slider-row";
      row.innerHTML = `<label for="${id}-${s.key}">${s.label}</label>
        <input type="range" id="${id}-${s.key}" min="${s.min}" max="${s.max}" step="${s.step}">
        <output for="${id}-${s.key}"></output>`;
      box.append(row);
      const input = row.querySelector("input");
      this.guard.watch(input);
      input.addEventListener("input", () => this.onSlider(s.key, Number(input.value)));
      input.addEventListener("change", () => this.throttle.flush());
      this.inputs[s.key] = input;
      this.outputs[s.key] = row.querySelector("output");
    }
    this.guard.watch(this.select);
    this.guard.watch(this.reverse);
    this.select.addEventListener("change", () => {
      if (!isColormapName(this.select.value)) return;
      this.state.colour = { kind: "colormap", name: this.select.value };
      this.changed();
      this.throttle.flush();
    });
    this.reverse.addEventListener("change", () => {
      this.state.reverse = this.reverse.checked;
      this.changed();
      this.throttle.flush();
    });
    this.importButton.addEventListener("click", () => this.importFile.click());
    this.importFile.addEventListener("change", () => {
      const file = this.importFile.files?.[0];
      this.importFile.value = "";
      if (file) this.importPreset(file);
    });
    this.watchCurve();
    this.render();
  }

  setEnabled(enabled) {
    this.enabled = enabled;
    for (const el of [this.select, this.reverse, this.importButton, this.importFile, ...Object.values(this.inputs)]) el.disabled = !enabled;
    this.canvas.classList.toggle("editable", enabled);
  }

  setSourceName(name) {
    this.nameEl.textContent = name || "—";
  }

  /** The scene's transfer function of this source (SceneState), shown unless the user is at it. */
  setFromScene(tf) {
    this.guard.apply(() => {
      this.state = describe(tf);
      if (this.state.opacity.kind !== "points" || this.selected >= this.state.opacity.points.length) this.selected = -1;
      this.render();
    });
  }

  /** The histogram of the frame on screen (its range entry's "histogram"), or null; redrawn when it changed. */
  setHistogram(counts) {
    const key = Array.isArray(counts) ? counts.join(",") : "";
    if (key === this.histogramKey) return;
    this.histogramKey = key;
    this.histogram = Array.isArray(counts) && counts.length ? counts : null;
    this.canvas.dataset.histogram = key;
    this.draw();
  }

  onSlider(key, value) {
    if (this.state.opacity.kind !== "erf") this.state.opacity = { kind: "erf", erf: { ...ERF_DEFAULT } };
    this.state.opacity.erf[key] = value;
    this.selected = -1;
    this.changed();
  }

  changed() {
    this.render();
    const doc = this.document();
    if (doc) this.throttle.send(doc);
  }

  /** The transfer-function document of the current state, or null when there is no colour yet. */
  document() {
    const s = this.state;
    let doc;
    if (s.colour?.kind === "colormap") doc = { colormap: s.colour.name };
    else if (s.colour?.kind === "points") doc = { points: s.colour.points.map((p) => p.slice(0, 4)) };
    else return null;
    doc.reverse = s.reverse;
    const o = s.opacity;
    if (o.kind === "erf") doc.opacity = { erf: { slope: o.erf.slope, offset_x: o.erf.offset_x, offset_y: o.erf.offset_y } };
    else if (o.kind === "points") doc.opacity = opacityDocument(validPoints(o.points) ? o.points : editablePoints(o.points));
    else doc.opacity = o.value;
    return doc;
  }

  // --- the curve's control points ------------------------------------------------------------------

  /** The points being edited: the opacity turned into points (the first edit of an erf curve does it). */
  editPoints() {
    if (this.state.opacity.kind !== "points" || !validPoints(this.state.opacity.points))
      this.state.opacity = { kind: "points", points: pointsOf(this.state) };
    return this.state.opacity.points;
  }

  setPoints(points) {
    this.state.opacity = { kind: "points", points };
    this.guard.touch();
    this.changed();
  }

  /** Canvas pixels of a pointer event, and the canvas pixels per CSS pixel. */
  canvasPoint(e) {
    const r = this.canvas.getBoundingClientRect();
    const sx = this.canvas.width / (r.width || 1), sy = this.canvas.height / (r.height || 1);
    return { x: (e.clientX - r.left) * sx, y: (e.clientY - r.top) * sy, scale: sx };
  }

  pick(p) {
    if (this.state.opacity.kind !== "points") return -1;
    const g = curveGeometry(this.canvas.width, this.canvas.height);
    return pickPoint(this.state.opacity.points, ([x, a]) => [g.px(x), g.py(a)], p.x, p.y, PICK_RADIUS_CSS * p.scale);
  }

  watchCurve() {
    const c = this.canvas;
    c.addEventListener("pointerdown", (e) => {
      if (!this.enabled || e.button !== 0 || this.drag) return;
      const p = this.canvasPoint(e);
      const g = curveGeometry(c.width, c.height);
      if (p.y >= g.top) return;  // the colour strip
      e.preventDefault();
      c.focus({ preventScroll: true });
      let i = this.pick(p);
      if (i < 0) {
        // A click beside the points adds one there (the erf curve or a constant first becomes points).
        const added = insertPoint(this.editPoints(), g.x(p.x), g.a(p.y));
        if (added.index < 0) {
          this.onError(added.points.length >= MAX_POINTS ? `At most ${MAX_POINTS} points.` : "Too close to a point: drag that one.");
          return;
        }
        i = added.index;
        this.selected = i;
        this.setPoints(added.points);
      } else {
        this.selected = i;
        this.draw();
      }
      c.setPointerCapture(e.pointerId);
      this.drag = { id: e.pointerId, index: i };
      this.guard.hold(true);
    });
    c.addEventListener("pointermove", (e) => {
      const d = this.drag;
      if (!d || e.pointerId !== d.id) return;
      const p = this.canvasPoint(e);
      const g = curveGeometry(c.width, c.height);
      this.setPoints(movePoint(this.editPoints(), d.index, g.x(p.x), g.a(p.y)));
    });
    const end = (e) => {
      const d = this.drag;
      if (!d || e.pointerId !== d.id) return;
      this.drag = null;
      this.throttle.flush();
      this.guard.hold(false);
    };
    c.addEventListener("pointerup", end);
    c.addEventListener("pointercancel", end);
    c.addEventListener("lostpointercapture", end);
    c.addEventListener("dblclick", (e) => {
      if (!this.enabled) return;
      const i = this.pick(this.canvasPoint(e));
      if (i >= 0) this.deletePoint(i);
    });
    c.addEventListener("keydown", (e) => {
      if (this.enabled && this.key(e)) {
        e.preventDefault();
        e.stopPropagation();  // the arrows are the curve's here, not the camera's
      }
    });
  }

  deletePoint(i) {
    const points = this.editPoints();
    const fewer = removePoint(points, i);
    if (fewer === points) {
      this.onError("The curve keeps at least two points.");
      return;
    }
    this.selected = Math.min(i, fewer.length - 1);
    this.setPoints(fewer);
    this.throttle.flush();
  }

  /** Keys on the focused curve: PageUp/PageDown choose a point, arrows move it, Insert adds one, Delete removes it. */
  key(e) {
    const moves = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] };
    if (e.key === "PageUp" || e.key === "PageDown") {
      const n = this.editPoints().length;
      this.selected = this.selected < 0 ? 0 : (this.selected + (e.key === "PageDown" ? 1 : n - 1)) % n;
      this.draw();
      return true;
    }
    if (moves[e.key]) {
      const points = this.editPoints();
      if (this.selected < 0) this.selected = 0;
      const step = e.shiftKey ? KEY_STEP_LARGE : KEY_STEP, [dx, da] = moves[e.key];
      const [x, a] = points[this.selected];
      this.setPoints(movePoint(points, this.selected, x + dx * step, a + da * step));
      return true;
    }
    if (e.key === "Insert") {
      const points = this.editPoints();
      const i = Math.max(0, Math.min(this.selected, points.length - 2));
      const mid = (points[i][0] + points[i + 1][0]) / 2;
      const added = insertPoint(points, mid, (points[i][1] + points[i + 1][1]) / 2);
      if (added.index >= 0) {
        this.selected = added.index;
        this.setPoints(added.points);
      }
      return true;
    }
    if ((e.key === "Delete" || e.key === "Backspace") && this.selected >= 0) {
      this.deletePoint(this.selected);
      return true;
    }
    return false;
  }

  // --- a ParaView preset ------------------------------------------------------------------------------

  async importPreset(file) {
    let doc;
    try {
      doc = JSON.parse(await file.text());
    } catch (e) {
      this.onError(`${file.name}: not JSON (${e.message})`);
      return;
    }
    const r = parsePreset(doc);
    if (!r.ok) {
      this.onError(`${file.name}: ${r.error}`);
      return;
    }
    // The preset's colours; its opacity when it has Points, else the current opacity stays.
    const tf = { paraview: r.preset, reverse: false };
    if (!r.preset.Points) {
      const current = this.document();
      if (current) tf.opacity = current.opacity;
    }
    this.state = describe(tf);
    this.selected = -1;
    this.guard.touch();
    this.render();
    this.throttle.send(tf);
    this.throttle.flush();
  }

  // --- drawing ---------------------------------------------------------------------------------------

  draw() {
    const o = this.state.opacity;
    const points = o.kind === "points" ? o.points : [];
    drawTransferFunction(this.canvas, this.state, { histogram: this.histogram, points, selected: this.selected });
    this.canvas.dataset.points = JSON.stringify(points);
  }

  render() {
    const s = this.state;
    if (s.colour?.kind === "colormap") this.select.value = s.colour.name;
    else {
      this.custom.textContent = s.colour?.label ?? "custom";
      this.select.value = "";
    }
    this.reverse.checked = s.reverse;
    const erfParams = s.opacity.kind === "erf" ? s.opacity.erf : ERF_DEFAULT;
    for (const sl of SLIDERS) {
      this.inputs[sl.key].value = String(erfParams[sl.key]);
      this.outputs[sl.key].textContent = Number(erfParams[sl.key]).toFixed(sl.digits);
    }
    const o = s.opacity;
    this.pointsInfo.textContent = o.kind === "points" ? `${o.points.length} points` : o.kind === "erf" ? "erf curve" : `constant ${o.value}`;
    if (o.kind === "points") {
      this.note.hidden = false;
      this.note.textContent = "Moving an erf slider replaces the points with the erf curve.";
    } else this.note.hidden = true;
    this.draw();
    drawTransferFunction(this.mini, s);
  }
}
