// The range control of one source (beside its transfer-function editor, panel F2): how the values
// are mapped to the transfer function's [0, 1] — percentiles (the default), the global min and max,
// or a fixed [min, max] typed in the unit the frame shows — and a Lock that fixes the range to the one
// the frame on screen was rendered with. The scene's range (docs/SCENE.md) is in the simulation's own
// units; the frame header gives the factor to those shown (unit_si), so what is typed is divided by it.
// Input that the scene would refuse is never sent: the field says why.

import { FLOAT_MAX, checkRange, formatUnit } from "./protocol.js";
import { Guard } from "./guard.js";

export const DEFAULT_PERCENTILE = Object.freeze([0.01, 99.99]);

/** A scene range as the control shows it: {mode: "percentile", lo, hi} | {mode: "auto"} | {mode: "fixed", min, max} (raw). */
export function rangeState(range) {
  if (range === "auto") return { mode: "auto" };
  if (Array.isArray(range) && range.length === 2) return { mode: "fixed", min: range[0], max: range[1] };
  const p = range?.percentile;
  if (Array.isArray(p) && p.length === 2) return { mode: "percentile", lo: p[0], hi: p[1] };
  return { mode: "percentile", lo: DEFAULT_PERCENTILE[0], hi: DEFAULT_PERCENTILE[1] };  // a scene without a range
}

/** A number typed into a field: "" (what a number input gives for text it cannot read) is not 0. */
export const parseField = (text) => (String(text).trim() === "" ? NaN : Number(text));

const ok = (value) => ({ ok: true, value });
const fail = (field, error) => ({ ok: false, field, error });

/** {"percentile": [lo, hi]} from two percents, or {ok: false, field: "lo" | "hi", error}. */
export function percentileRange(lo, hi) {
  if (!Number.isFinite(lo)) return fail("lo", "lo % is not a number");
  if (!Number.isFinite(hi)) return fail("hi", "hi % is not a number");
  if (lo < 0 || lo > 100) return fail("lo", "lo % must be in [0, 100]");
  if (hi < 0 || hi > 100) return fail("hi", "hi % must be in [0, 100]");
  if (!(Math.fround(lo) < Math.fround(hi))) return fail("hi", "hi % must be above lo %");
  return ok({ percentile: [lo, hi] });
}

/**
 * [min, max] in the simulation's units from two values in the unit shown (raw = shown / unitSi),
 * rounded to single precision as the scene keeps them; or {ok: false, field: "min" | "max", error}.
 */
export function fixedRange(min, max, unitSi = 1) {
  if (!Number.isFinite(min)) return fail("min", "min is not a number");
  if (!Number.isFinite(max)) return fail("max", "max is not a number");
  if (!(Number.isFinite(unitSi) && unitSi > 0)) return fail("min", "the frame gives no unit factor");
  const lo = min / unitSi, hi = max / unitSi;
  if (Math.abs(lo) > FLOAT_MAX) return fail("min", "min is beyond single precision");
  if (Math.abs(hi) > FLOAT_MAX) return fail("max", "max is beyond single precision");
  const range = [Math.fround(lo), Math.fround(hi)];
  if (!(range[0] < range[1])) return fail("max", "max must be above min");
  return ok(range);
}

/** The fixed range of a frame's range entry (Lock): its min and max in the simulation's units. */
export function lockRange(entry) {
  if (!entry) return fail("min", "no frame with a range yet");
  if (entry.min === entry.max) return fail("min", `${entry.source} is one value everywhere: there is no range to lock`);
  return fixedRange(entry.min, entry.max, entry.unit_si ?? 1);
}

/** The SceneUpdate document that sets source `index`'s range (entry i of "sources" is source i). */
export function rangeUpdate(index, range) {
  const e = checkRange(range);
  if (e) throw new Error(`not a range: ${e}`);
  return { sources: index === 0 ? [{ range }] : [{}, { range }] };
}

/** A number for a field: 7 significant digits (single precision), exponents where long. */
export function fieldText(v) {
  if (!Number.isFinite(v)) return "";
  if (v === 0) return "0";
  const a = Math.abs(v);
  return a >= 1e-3 && a < 1e6 ? String(Number(v.toPrecision(7))) : v.toExponential(6).replace(/\.?0+e/, "e").replace("e+", "e");
}

let uid = 0;

/**
 * The control of source `index` (0 = A, 1 = B) built into `root`. onChange(range) is called with a
 * valid scene range to send; it returns whether it was sent.
 */
export class RangeControl {
  constructor(root, index, onChange) {
    this.root = root;
    this.index = index;
    this.onChange = onChange;
    this.guard = new Guard();
    this.state = rangeState(undefined);
    this.sourceName = null;
    this.entry = null;     // the frame's range entry of this source
    this.locked = null;    // the raw [min, max] Lock sent, while the scene keeps it
    const letter = "AB"[index];
    const id = `range-${letter.toLowerCase()}-${++uid}`;
    root.classList.add("range-control", "full");
    root.innerHTML = `
      <div class="range-row">
        <label for="${id}-mode">Range</label>
        <select id="${id}-mode" class="range-mode steer-control" aria-label="How source ${letter}'s range is chosen">
          <option value="percentile">percentile</option>
          <option value="auto">auto (min–max)</option>
          <option value="fixed">fixed</option>
        </select>
        <button type="button" class="range-lock steer-control" title="Fix source ${letter}'s range to the one the frame shown was rendered with">Lock</button>
      </div>
      <div class="range-row range-percentile">
        <label for="${id}-lo">lo</label>
        <input type="number" id="${id}-lo" class="range-lo steer-control" min="0" max="100" step="any" aria-label="Source ${letter}: low percentile (%)">
        <span class="range-unit">%</span>
        <label for="${id}-hi">hi</label>
        <input type="number" id="${id}-hi" class="range-hi steer-control" min="0" max="100" step="any" aria-label="Source ${letter}: high percentile (%)">
        <span class="range-unit">%</span>
      </div>
      <div class="range-row range-fixed" hidden>
        <label for="${id}-min">min</label>
        <input type="number" id="${id}-min" class="range-min steer-control" step="any">
        <label for="${id}-max">max</label>
        <input type="number" id="${id}-max" class="range-max steer-control" step="any">
        <span class="range-unit range-fixed-unit"></span>
      </div>
      <p class="range-error" role="alert" hidden></p>`;
    const q = (cls) => root.querySelector(cls);
    this.mode = q(".range-mode");
    this.lock = q(".range-lock");
    this.fields = { lo: q(".range-lo"), hi: q(".range-hi"), min: q(".range-min"), max: q(".range-max") };
    this.percentileRow = q(".range-percentile");
    this.fixedRow = q(".range-fixed");
    this.fixedUnit = q(".range-fixed-unit");
    this.error = q(".range-error");
    this.fields.lo.value = fieldText(DEFAULT_PERCENTILE[0]);
    this.fields.hi.value = fieldText(DEFAULT_PERCENTILE[1]);
    this.guard.watch(this.mode);
    for (const [key, input] of Object.entries(this.fields)) {
      this.guard.watch(input);
      // While a field has the focus the scene's echoes (a camera move somewhere) must not retype it.
      input.addEventListener("focus", () => this.guard.hold(true));
      input.addEventListener("blur", () => this.guard.hold(false));
      input.addEventListener("input", () => this.check(key === "lo" || key === "hi" ? "percentile" : "fixed"));
      input.addEventListener("change", () => this.commit(key === "lo" || key === "hi" ? "percentile" : "fixed"));
    }
    this.mode.addEventListener("change", () => this.onMode());
    this.lock.addEventListener("click", () => this.onLock());
    this.showUnit();
    this.render();
  }

  // --- what the user does ----------------------------------------------------------------------------

  onMode() {
    const mode = this.mode.value;
    this.showRows(mode);
    if (mode === "auto") {
      this.clearError();
      this.send("auto");
      return;
    }
    // Fixed starts from the range on screen unless the fields still hold this source's last one.
    if (mode === "fixed" && !(Number.isFinite(parseField(this.fields.min.value)) && Number.isFinite(parseField(this.fields.max.value)))) {
      if (this.entry && this.entry.min < this.entry.max) {
        this.fields.min.value = fieldText(this.entry.min);
        this.fields.max.value = fieldText(this.entry.max);
      }
    }
    this.commit(mode);
  }

  onLock() {
    const r = lockRange(this.entry);
    if (!r.ok) {
      this.showError(null, r.error);
      return;
    }
    this.clearError();
    this.mode.value = "fixed";
    this.showRows("fixed");
    this.fields.min.value = fieldText(this.entry.min);
    this.fields.max.value = fieldText(this.entry.max);
    if (this.send(r.value)) this.locked = r.value;
  }

  /** The range the fields of `mode` say, or the reason they say none (shown on the field at fault). */
  read(mode) {
    const f = this.fields;
    return mode === "percentile"
      ? percentileRange(parseField(f.lo.value), parseField(f.hi.value))
      : fixedRange(parseField(f.min.value), parseField(f.max.value), this.entry?.unit_si ?? 1);
  }

  /** While typing: mark the field at fault, send nothing. */
  check(mode) {
    const r = this.read(mode);
    if (r.ok) this.clearError();
    else this.showError(this.fields[r.field], r.error);
    return r;
  }

  /** A field committed (Enter, leaving it) or the mode changed: send when valid. */
  commit(mode) {
    if (this.mode.value !== mode) return;
    const r = this.check(mode);
    if (r.ok) this.send(r.value);
  }

  send(range) {
    this.locked = null;
    const sent = this.onChange(range);
    // Not sent (no source B, not connected; the caller said why): show the simulation's range again.
    if (!sent) this.render();
    return sent;
  }

  showError(field, message) {
    for (const input of Object.values(this.fields)) {
      input.setCustomValidity(input === field ? message : "");
      input.title = input === field ? message : "";
    }
    this.error.textContent = message;
    this.error.hidden = false;
  }

  clearError() {
    for (const input of Object.values(this.fields)) {
      input.setCustomValidity("");
      input.title = "";
    }
    this.error.hidden = true;
    this.error.textContent = "";
  }

  // --- what the simulation says -----------------------------------------------------------------

  /** The scene's source (SceneState), or null when it has none at this index. */
  setFromScene(source) {
    const name = source?.name ?? null;
    if (name !== this.sourceName) {
      // Another quantity: the last fixed values were in another unit.
      this.sourceName = name;
      this.fields.min.value = "";
      this.fields.max.value = "";
      this.locked = null;
    }
    const state = rangeState(source?.range);
    // The echo writes the shortest decimal of each single-precision number: compare as floats.
    const still = state.mode === "fixed" && Math.fround(state.min) === this.locked?.[0] && Math.fround(state.max) === this.locked?.[1];
    if (!still) this.locked = null;
    this.guard.apply(() => {
      this.state = state;
      this.render();
    });
  }

  /** The range entry of this source in the frame shown (its unit and unit_si), or null. */
  setFrameRange(entry) {
    const unitChanged = (entry?.unit ?? "") !== (this.entry?.unit ?? "") || (entry?.unit_si ?? 1) !== (this.entry?.unit_si ?? 1);
    this.entry = entry;
    if (!unitChanged) return;
    this.showUnit();
    if (this.state.mode === "fixed") this.guard.apply(() => this.render());
  }

  /** The raw range this client locked the source to, while the scene still has it (for the legend). */
  lockedRange() {
    return this.locked;
  }

  showUnit() {
    const unit = formatUnit(this.entry?.unit ?? "");
    const shown = unit || "simulation units";
    this.fixedUnit.textContent = shown;
    const letter = "AB"[this.index];
    this.fields.min.setAttribute("aria-label", `Source ${letter}: fixed minimum (${shown})`);
    this.fields.max.setAttribute("aria-label", `Source ${letter}: fixed maximum (${shown})`);
  }

  showRows(mode) {
    this.percentileRow.hidden = mode !== "percentile";
    this.fixedRow.hidden = mode !== "fixed";
  }

  render() {
    const s = this.state;
    this.mode.value = s.mode;
    this.showRows(s.mode);
    this.clearError();
    if (s.mode === "percentile") {
      this.fields.lo.value = fieldText(s.lo);
      this.fields.hi.value = fieldText(s.hi);
    } else if (s.mode === "fixed") {
      const unitSi = this.entry?.unit_si ?? 1;
      this.fields.min.value = fieldText(s.min * unitSi);
      this.fields.max.value = fieldText(s.max * unitSi);
    }
  }
}
