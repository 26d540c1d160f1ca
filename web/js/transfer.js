// The transfer-function editor of one source (thesis §6, SPEC §4): a colour scale, and the opacity
// A(x) = clamp(erf(s·(x − ox))·oy + oy, 0, 1) set by three sliders (x-offset, slope, y-offset) with a
// live curve drawn over the colour bar. Emits SceneUpdate transfer functions of the form
// {"colormap": NAME, "reverse": bool, "opacity": {"erf": {"slope", "offset_x", "offset_y"}}}.

import { COLORMAP_NAMES, COLORMAP_LABELS, colormapColor, pointsColor, isColormapName } from "./colormaps.js";
import { Guard, Throttle } from "./guard.js";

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
  for (let i = 0; i < rgb.length; i += 4) points.push([x1 > x0 ? (rgb[i] - x0) / (x1 - x0) : 0, rgb[i + 1], rgb[i + 2], rgb[i + 3]]);
  return points;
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
    if (points) out.colour = { kind: "points", label: "ParaView preset", points };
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

/** Draws the colour bar, the colours weighted by opacity, and the opacity curve. */
export function drawTransferFunction(canvas, d) {
  const ctx = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height;
  const bar = Math.max(4, Math.round(h * 0.18));
  const top = h - bar;
  ctx.clearRect(0, 0, w, h);
  ctx.fillStyle = "#111";
  ctx.fillRect(0, 0, w, top);
  for (let px = 0; px < w; ++px) {
    const x = (px + 0.5) / w;
    const [r, g, b] = colourAt(d, x).map((c) => Math.round(255 * c));
    const a = opacityAt(d, x);
    ctx.fillStyle = `rgba(${r},${g},${b},${a})`;
    ctx.fillRect(px, 0, 1, top);
    ctx.fillStyle = `rgb(${r},${g},${b})`;
    ctx.fillRect(px, top, 1, bar);
  }
  ctx.beginPath();
  for (let px = 0; px <= w; ++px) {
    const y = (1 - opacityAt(d, px / w)) * (top - 3) + 1.5;
    if (px === 0) ctx.moveTo(px, y);
    else ctx.lineTo(px, y);
  }
  ctx.lineWidth = 2;
  ctx.strokeStyle = "#fff";
  ctx.shadowColor = "#000";
  ctx.shadowBlur = 2;
  ctx.stroke();
  ctx.shadowBlur = 0;
}

const SLIDERS = [
  { key: "offset_x", label: "x-offset", min: 0, max: 1, step: 0.005, digits: 3 },
  { key: "slope", label: "slope", min: 0, max: 50, step: 0.1, digits: 1 },
  { key: "offset_y", label: "y-offset", min: 0, max: 1, step: 0.005, digits: 3 },
];

let uid = 0;

/**
 * Editor of source `index` ("A" = 0, "B" = 1) built into `root`. onChange(tfDocument) is called,
 * at most once per animation frame, with the transfer function to send.
 */
export class TransferEditor {
  constructor(root, index, onChange) {
    this.root = root;
    this.index = index;
    this.onChange = onChange;
    this.guard = new Guard();
    this.state = describe(null);
    this.state.colour = { kind: "colormap", name: index === 0 ? "red-green" : "temperature" };
    this.throttle = new Throttle((doc) => this.onChange(doc));
    const id = `tf${index}-${++uid}`;
    const letter = "AB"[index];
    root.innerHTML = "";
    root.classList.add("tf-editor");
    root.innerHTML = `
      <div class="tf-title"><span class="tf-letter">${letter}</span> <span class="tf-name">—</span></div>
      <canvas class="tf-curve" width="256" height="72" role="img" aria-label="Transfer function ${letter}: colour scale and opacity curve"></canvas>
      <div class="tf-row full">
        <label for="${id}-map">Colour scale</label>
        <select id="${id}-map" class="tf-map"></select>
        <label class="check"><input type="checkbox" class="tf-reverse"> reverse</label>
      </div>
      <div class="tf-sliders full"></div>
      <div class="tf-note full" hidden></div>`;
    this.nameEl = root.querySelector(".tf-name");
    this.canvas = root.querySelector(".tf-curve");
    this.select = root.querySelector(".tf-map");
    this.reverse = root.querySelector(".tf-reverse");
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
    this.render();
  }

  setEnabled(enabled) {
    for (const el of [this.select, this.reverse, ...Object.values(this.inputs)]) el.disabled = !enabled;
  }

  setSourceName(name) {
    this.nameEl.textContent = name || "—";
  }

  /** The scene's transfer function of this source (SceneState), shown unless the user is at it. */
  setFromScene(tf) {
    this.guard.apply(() => {
      this.state = describe(tf);
      this.render();
    });
  }

  onSlider(key, value) {
    if (this.state.opacity.kind !== "erf") this.state.opacity = { kind: "erf", erf: { ...ERF_DEFAULT } };
    this.state.opacity.erf[key] = value;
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
    else if (o.kind === "points") doc.opacity = { points: o.points.map((p) => p.slice(0, 2)) };
    else doc.opacity = o.value;
    return doc;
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
    if (s.opacity.kind !== "erf") {
      this.note.hidden = false;
      this.note.textContent = `Opacity is ${s.opacity.kind === "points" ? "piecewise linear" : "constant"}; a slider replaces it with the erf curve.`;
    } else this.note.hidden = true;
    drawTransferFunction(this.canvas, s);
  }
}
