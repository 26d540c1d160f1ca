// The colour legend over the image: one per source that contributes to the picture, drawn from the
// range the frame on screen was rendered with (its header's "ranges", PROTOCOL §1) and the source's
// transfer function from the SceneState (so its colours are the renderer's: transfer.js and
// colormaps.js). A bar of the colours over a checkerboard with the opacity as alpha, the full colours
// in a strip beside it, 4–6 ticks at nice numbers, the quantity and unit as title and a line saying
// how the range was chosen. The pure parts (ticks, the model) are exported for the unit test.

import { formatUnit, formatValue } from "./protocol.js";
import { colourAt, describe, opacityAt } from "./transfer.js";

// Tick steps m·10^k: the usual mantissas first; the second row only where none of the first gives
// 4 to 6 ticks (about one range in ten: a span of 6 to 7 steps of 1, 2 or 5).
const STEP_TIERS = [[1, 2, 2.5, 5], [1.5, 3, 4, 7.5]];
const MIN_TICKS = 4, MAX_TICKS = 6;

/** The exponent of v's leading digit (robust where Math.log10 rounds: 1000 → 3). */
const exponentOf = (v) => Number(Math.abs(v).toExponential().split("e")[1]);

/**
 * Nice tick values within [min, max]: multiples of one step m·10^k, 4 to 6 of them (5 preferred).
 * Returns {step, place, values}: place is the decimal exponent of the step's last significant digit
 * (the labels need digits down to it). Empty values for a range that is not min < max.
 */
export function niceTicks(min, max) {
  const span = max - min;
  if (!(Number.isFinite(min) && Number.isFinite(max) && span > 0)) return { step: 0, place: 0, values: [] };
  // A tick within a hair of an end counts as inside (float noise in k·step); it is drawn at the end.
  const eps = span * 1e-9;
  const k0 = exponentOf(span);
  for (const tier of STEP_TIERS) {
    let best = null;
    for (let k = k0 - 2; k <= k0; ++k)
      for (const m of tier) {
        const step = m * 10 ** k;
        const first = Math.ceil((min - eps) / step), last = Math.floor((max + eps) / step);
        const n = last - first + 1;
        if (n < MIN_TICKS || n > MAX_TICKS) continue;
        if (best && Math.abs(n - 5) >= Math.abs(best.n - 5)) continue;
        best = { n, step, first, last, place: Number.isInteger(m) ? k : k - 1 };
      }
    if (best) {
      const values = [];
      // Rounded two digits below the step's last one: drops the float noise of i·step (0.30000000000000004 → 0.3).
      for (let i = best.first; i <= best.last; ++i) {
        const v = i * best.step;
        values.push(i === 0 ? 0 : Number(v.toPrecision(Math.min(17, Math.max(1, exponentOf(v) - best.place + 3)))));
      }
      return { step: best.step, place: best.place, values };
    }
  }
  return { step: 0, place: 0, values: [] };  // not reached for a finite min < max
}

/** A tick's label: formatValue's style with the digits the step needs (2.5e11, not 2.50e11; 1001.5, not 1e3). */
export function tickLabel(v, place) {
  if (v === 0) return "0";
  const digits = Math.min(15, Math.max(1, exponentOf(v) - place + 1));
  return formatValue(v, "", digits);
}

const DEFAULT_TF = { colormap: "grayscale", opacity: { points: [[0, 0], [1, 1]] } };  // a source without one (docs/SCENE.md)
const DEFAULT_RANGE = { percentile: [0.01, 99.99] };
// The text of a transfer function for the legend's key, made once per document (a table has up to
// 4096 entries; the scene, and with it each document, is replaced only when a SceneState arrives).
const tfTexts = new WeakMap();
function tfText(tf) {
  if (!tfTexts.has(tf)) tfTexts.set(tf, JSON.stringify(tf));
  return tfTexts.get(tf);
}
const close = (a, b) => Math.abs(a - b) <= 1e-6 * Math.max(Math.abs(a), Math.abs(b), Number.MIN_VALUE);

/**
 * Which sources the picture shows: A unless its weight is 0, B when it exists and A's weight is
 * below 1. With one source the renderer ignores weight_a (it draws that source at full weight).
 */
export function visibleSources(scene) {
  const n = Math.min(2, (scene?.sources ?? []).length);
  const w = typeof scene?.weight_a === "number" ? scene.weight_a : 1;
  if (n === 1) return [0];
  return [0, 1].filter((i) => i < n && (i === 0 ? w > 0 : w < 1));
}

/**
 * The header's range entry of scene source i: by position when there is one entry per source (the
 * protocol's order), else by name (a simulation leaves out a source whose range is not finite).
 */
export function rangeEntry(header, scene, i) {
  const ranges = Array.isArray(header?.ranges) ? header.ranges : [];
  const sources = scene?.sources ?? [];
  if (ranges.length === sources.length) return ranges[i] ?? null;
  const name = sources[i]?.name;
  const matching = ranges.filter((r) => r.source === name);
  return matching.length === 1 ? matching[0] : null;
}

/** How the range was chosen, in words: "auto (min–max)", "percentile 0.01–99.99 %", "fixed", "locked". */
export function rangeHow(entry, sceneRange, lock) {
  const mode = entry.mode ?? "auto";
  if (mode === "percentile") {
    const p = sceneRange?.percentile;
    return Array.isArray(p) ? `percentile ${p[0]}–${p[1]} %` : "percentile";
  }
  if (mode === "fixed") {
    const unitSi = entry.unit_si ?? 1;
    return lock && close(lock[0], entry.min / unitSi) && close(lock[1], entry.max / unitSi) ? "locked" : "fixed";
  }
  return "auto (min–max)";
}

/**
 * The legends of a frame: for each visible source with a range entry, {index, letter, source, unit,
 * min, max, mode, how, constant (the sentence for a source that is one value everywhere, or ""),
 * ticks: [{value, label, at (0 at min … 1 at max)}], tf (the transfer function document), key (equal
 * keys draw the same legend)}. locks[i]: the raw [min, max] this client locked source i to, or null.
 */
export function legendModel(header, scene, locks = []) {
  const out = [];
  for (const i of visibleSources(scene)) {
    const entry = rangeEntry(header, scene, i);
    if (!entry) continue;
    const source = scene.sources[i];
    const unit = formatUnit(entry.unit ?? "");
    const how = rangeHow(entry, source.range ?? DEFAULT_RANGE, locks[i] ?? null);
    const constant = entry.min === entry.max ? `${entry.source} = ${formatValue(entry.min, entry.unit ?? "")} everywhere` : "";
    const t = constant ? { values: [], place: 0 } : niceTicks(entry.min, entry.max);
    const ticks = t.values.map((value) => ({
      value,
      label: tickLabel(value, t.place),
      at: Math.min(1, Math.max(0, (value - entry.min) / (entry.max - entry.min))),
    }));
    const tf = source.transfer_function ?? DEFAULT_TF;
    out.push({
      index: i, letter: "AB"[i], source: entry.source, unit, min: entry.min, max: entry.max, mode: entry.mode ?? "auto",
      how, constant, ticks, tf,
      key: JSON.stringify([entry.source, entry.min, entry.max, unit, how]) + tfText(tf),
    });
  }
  return out;
}

/** The bar: value 1 at the top; left the colours over a checkerboard with the opacity as alpha, right the full colours. */
export function drawLegendBar(canvas, tf) {
  const d = describe(tf);
  const ctx = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height;
  const strip = Math.max(4, Math.round(w * 0.3));
  const left = w - strip, cell = 4;
  ctx.clearRect(0, 0, w, h);
  for (let y = 0; y < h; y += cell)
    for (let x = 0; x < left; x += cell) {
      ctx.fillStyle = ((x + y) / cell) % 2 ? "#9a9a9a" : "#5a5a5a";
      ctx.fillRect(x, y, Math.min(cell, left - x), cell);
    }
  for (let py = 0; py < h; ++py) {
    const v = 1 - (py + 0.5) / h;
    const [r, g, b] = colourAt(d, v).map((c) => Math.round(255 * c));
    ctx.fillStyle = `rgba(${r},${g},${b},${opacityAt(d, v)})`;
    ctx.fillRect(0, py, left, 1);
    ctx.fillStyle = `rgb(${r},${g},${b})`;
    ctx.fillRect(left, py, strip, 1);
  }
}

/** The two legends (A and B) in `root`, each redrawn only when its model's key changes. */
export class Legend {
  constructor(root) {
    this.root = root;
    this.items = [0, 1].map((i) => this.build(i));
    this.enabled = true;
    this.last = [];
  }

  build(i) {
    const letter = "AB"[i];
    const el = document.createElement("figure");
    el.className = "legend";
    el.id = `legend-${letter.toLowerCase()}`;
    el.hidden = true;
    el.innerHTML = `
      <figcaption class="legend-title"><span class="legend-letter">${letter}</span> <span class="legend-name"></span>
        <span class="legend-unit"></span></figcaption>
      <div class="legend-body">
        <canvas class="legend-bar" width="22" height="112" role="img"></canvas>
        <ol class="legend-ticks"></ol>
      </div>
      <p class="legend-constant" hidden></p>
      <p class="legend-how"></p>`;
    this.root.append(el);
    return {
      el, key: null,
      name: el.querySelector(".legend-name"), unit: el.querySelector(".legend-unit"),
      body: el.querySelector(".legend-body"), bar: el.querySelector(".legend-bar"), ticks: el.querySelector(".legend-ticks"),
      constant: el.querySelector(".legend-constant"), how: el.querySelector(".legend-how"),
    };
  }

  /** Shows the legends of the frame on screen (legendModel's entries). */
  show(entries) {
    this.last = entries;
    if (!this.enabled) return;
    this.items.forEach((item, i) => {
      const m = entries.find((e) => e.index === i);
      item.el.hidden = !m;
      if (m && m.key !== item.key) this.fill(item, m);
    });
  }

  fill(item, m) {
    item.key = m.key;
    const range = m.constant || `${formatValue(m.min)} to ${formatValue(m.max, m.unit)}`;
    item.el.setAttribute("aria-label", `Colour legend of source ${m.letter}, ${m.source}: ${range}, range ${m.how}`);
    item.el.dataset.source = m.source;
    item.el.dataset.min = String(m.min);
    item.el.dataset.max = String(m.max);
    item.el.dataset.mode = m.mode;
    item.name.textContent = m.source;
    item.unit.textContent = m.unit || "simulation units";
    item.how.textContent = m.how;
    item.constant.textContent = m.constant;
    item.constant.hidden = !m.constant;
    item.body.hidden = !!m.constant;
    item.ticks.replaceChildren(...m.ticks.map((t) => {
      const li = document.createElement("li");
      li.className = "legend-tick";
      li.dataset.value = String(t.value);
      li.textContent = t.label;
      li.style.top = `${((1 - t.at) * 100).toFixed(3)}%`;  // CSSOM, which the page's CSP allows
      return li;
    }));
    if (!m.constant) {
      item.bar.setAttribute("aria-label", `Colour bar of ${m.source}: ${formatValue(m.min, m.unit)} at the bottom, ${formatValue(m.max, m.unit)} at the top; ` +
        "the left part shows the opacity over a checkerboard, the right the full colours");
      drawLegendBar(item.bar, m.tf);
    }
  }

  setEnabled(on) {
    this.enabled = on;
    this.root.hidden = !on;
    if (on) this.show(this.last);
  }

  clear() {
    this.last = [];
    for (const item of this.items) {
      item.el.hidden = true;
      item.key = null;
    }
  }
}
