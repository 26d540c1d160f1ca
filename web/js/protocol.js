// The WebSocket side of docs/PROTOCOL.md §2: what the server may send us, checked before use, and the
// steering messages we send, built so that they pass the server's checks.
//
// Every parse function returns either {ok: true, value} or {ok: false, error: "one line"}; the caller
// logs the error with console.warn and ignores the message. Nothing here throws on bad input.

export const MAX_TEXT_BYTES = 1 << 20;     // server → client text frames are at most 1 MiB
export const MAX_FRAME_HEADER = 64 << 10;  // a frame's JSON header
export const MAX_IMAGE_DIM = 16384;

const isObject = (v) => v !== null && typeof v === "object" && !Array.isArray(v);
const isFiniteNumber = (v) => typeof v === "number" && Number.isFinite(v);
const isCount = (v) => Number.isSafeInteger(v) && v >= 0;
const isVec = (v, n) => Array.isArray(v) && v.length === n && v.every(isFiniteNumber);
const inUnit = (v) => isFiniteNumber(v) && v >= 0 && v <= 1;

const ok = (value) => ({ ok: true, value });
const fail = (error) => ({ ok: false, error });

// --- server → client text messages -------------------------------------------------------------

function checkSimulation(v) {
  if (!isObject(v)) return "Simulation: value is not an object";
  if (typeof v.name !== "string" || v.name.length === 0 || v.name.length > 128) return "Simulation: bad name";
  if (!Number.isSafeInteger(v.width) || v.width < 1 || v.width > MAX_IMAGE_DIM) return "Simulation: bad width";
  if (!Number.isSafeInteger(v.height) || v.height < 1 || v.height > MAX_IMAGE_DIM) return "Simulation: bad height";
  if (v.sources !== undefined && !(Array.isArray(v.sources) && v.sources.every((s) => typeof s === "string" && s.length > 0)))
    return "Simulation: sources is not a list of names";
  // The server sends [] while the simulation has not reported its box yet.
  if (v.area !== undefined && v.area !== null && !(Array.isArray(v.area) && v.area.length === 0) && !isVec(v.area, 6))
    return "Simulation: area is not 6 numbers";
  return null;
}

function checkSimState(v) {
  if (!isObject(v)) return "SimState: value is not an object";
  for (const key of ["paused", "png_writer", "finished"])
    if (v[key] !== undefined && typeof v[key] !== "boolean") return `SimState: ${key} is not a boolean`;
  if (v.step !== undefined && !isCount(v.step)) return "SimState: step is not a count";
  return null;
}

function checkTransferFunction(tf, where) {
  if (!isObject(tf)) return `${where}: not an object`;
  if (tf.colormap !== undefined && typeof tf.colormap !== "string") return `${where}.colormap: not a string`;
  if (tf.reverse !== undefined && typeof tf.reverse !== "boolean") return `${where}.reverse: not a boolean`;
  if (tf.points !== undefined && !(Array.isArray(tf.points) && tf.points.length >= 2 && tf.points.every((p) => isVec(p, 4))))
    return `${where}.points: not a list of [x, r, g, b]`;
  if (tf.table !== undefined && !(Array.isArray(tf.table) && tf.table.length >= 2 && tf.table.every((p) => isVec(p, 4))))
    return `${where}.table: not a list of [r, g, b, a]`;
  const o = tf.opacity;
  if (o !== undefined) {
    if (isFiniteNumber(o)) return null;
    if (!isObject(o)) return `${where}.opacity: neither a number nor an object`;
    if (o.erf !== undefined) {
      if (!isObject(o.erf)) return `${where}.opacity.erf: not an object`;
      for (const k of ["slope", "offset_x", "offset_y"])
        if (o.erf[k] !== undefined && !isFiniteNumber(o.erf[k])) return `${where}.opacity.erf.${k}: not a number`;
    }
    if (o.points !== undefined && !(Array.isArray(o.points) && o.points.every((p) => isVec(p, 2))))
      return `${where}.opacity.points: not a list of [x, a]`;
  }
  return null;
}

export const FLOAT_MAX = 3.4028234663852886e38;  // the scene's numbers are single precision (docs/SCENE.md)
const isPercent = (v) => isFiniteNumber(v) && v >= 0 && v <= 100;

/**
 * A source's range (docs/SCENE.md): "auto", [min, max] in the simulation's own units with min < max
 * in single precision, or {"percentile": [lo, hi]} with 0 <= lo < hi <= 100. Returns null or why not.
 */
export function checkRange(r) {
  if (r === "auto") return null;
  if (Array.isArray(r)) {
    if (!isVec(r, 2) || !r.every((v) => Math.abs(v) <= FLOAT_MAX)) return "[min, max] is not two finite numbers";
    return Math.fround(r[0]) < Math.fround(r[1]) ? null : "min is not below max";
  }
  if (isObject(r)) {
    if (Object.keys(r).some((k) => k !== "percentile")) return "an object other than {\"percentile\": [lo, hi]}";
    const p = r.percentile;
    if (!isVec(p, 2) || !p.every(isPercent)) return "percentile is not two numbers in [0, 100]";
    return Math.fround(p[0]) < Math.fround(p[1]) ? null : "the low percentile is not below the high one";
  }
  return "neither \"auto\", [min, max] nor {\"percentile\": [lo, hi]}";
}

/** Checks the keys of a scene document (docs/SCENE.md) that the client reads. Unknown keys are kept. */
export function checkScene(s) {
  if (!isObject(s)) return "SceneState: value is not an object";
  if (s.image !== undefined) {
    if (!isObject(s.image)) return "SceneState.image: not an object";
    for (const k of ["width", "height"])
      if (s.image[k] !== undefined && !(Number.isSafeInteger(s.image[k]) && s.image[k] >= 1)) return `SceneState.image.${k}: bad size`;
  }
  if (s.camera !== undefined) {
    if (!isObject(s.camera)) return "SceneState.camera: not an object";
    for (const k of ["position", "focus", "up"])
      if (s.camera[k] !== undefined && !isVec(s.camera[k], 3)) return `SceneState.camera.${k}: not 3 numbers`;
    if (s.camera.fov_y_deg !== undefined && !(isFiniteNumber(s.camera.fov_y_deg) && s.camera.fov_y_deg > 0 && s.camera.fov_y_deg < 180))
      return "SceneState.camera.fov_y_deg: out of range";
  }
  if (s.background !== undefined && !(isVec(s.background, 3) && s.background.every(inUnit))) return "SceneState.background: not 3 numbers in [0, 1]";
  if (s.mode !== undefined && !["alpha", "iso", "mip"].includes(s.mode)) return "SceneState.mode: unknown mode";
  if (s.weight_a !== undefined && !inUnit(s.weight_a)) return "SceneState.weight_a: not in [0, 1]";
  if (s.iso_value !== undefined && !inUnit(s.iso_value)) return "SceneState.iso_value: not in [0, 1]";
  if (s.sources !== undefined) {
    if (!Array.isArray(s.sources) || s.sources.length > 2) return "SceneState.sources: not a list of at most 2";
    for (let i = 0; i < s.sources.length; ++i) {
      const src = s.sources[i];
      if (!isObject(src)) return `SceneState.sources[${i}]: not an object`;
      if (src.name !== undefined && typeof src.name !== "string") return `SceneState.sources[${i}].name: not a string`;
      if (src.range !== undefined) {
        const e = checkRange(src.range);
        if (e) return `SceneState.sources[${i}].range: ${e}`;
      }
      if (src.transfer_function !== undefined) {
        const e = checkTransferFunction(src.transfer_function, `SceneState.sources[${i}].transfer_function`);
        if (e) return e;
      }
    }
  }
  if (s.clip !== undefined) {
    if (!isObject(s.clip)) return "SceneState.clip: not an object";
    for (const k of ["min", "max"])
      if (s.clip[k] !== undefined && !(isVec(s.clip[k], 3) && s.clip[k].every(inUnit))) return `SceneState.clip.${k}: not 3 numbers in [0, 1]`;
  }
  return null;
}

const TEXT_CHECKS = {
  Simulation: (m) => checkSimulation(m.value),
  SceneState: (m) => checkScene(m.value),
  SimState: (m) => checkSimState(m.value),
  AvailableDataSource: (m) => (typeof m.value === "string" && m.value.length > 0 && m.value.length <= 4096 ? null : "AvailableDataSource: not a name"),
  Ack: (m) => (isCount(m.seq) ? null : "Ack: seq is not a count"),
  Error: (m) => (typeof m.message === "string" ? null : "Error: message is not a string"),
  Closed: (m) => (m.message === undefined || typeof m.message === "string" ? null : "Closed: message is not a string"),
};

/** Parses one server → client text frame. */
export function parseText(text) {
  if (typeof text !== "string") return fail("text frame is not a string");
  if (text.length > MAX_TEXT_BYTES) return fail(`text frame of ${text.length} characters is over the limit`);
  let msg;
  try {
    msg = JSON.parse(text);
  } catch (e) {
    return fail(`text frame is not JSON: ${e.message}`);
  }
  if (!isObject(msg) || typeof msg.type !== "string") return fail("text frame has no \"type\"");
  const check = TEXT_CHECKS[msg.type];
  if (!check) return fail(`unknown message type "${String(msg.type).slice(0, 64)}"`);
  const error = check(msg);
  return error ? fail(error) : ok(msg);
}

// --- server → client binary frames ---------------------------------------------------------------

// The keys of a frame's range entry (PROTOCOL §1, "The Image header"); mode, unit_si and histogram
// are optional (older simulations send none of them: "auto", 1 and no histogram).
const RANGE_KEYS = ["source", "min", "max", "unit", "mode", "unit_si", "histogram"];
export const MAX_HISTOGRAM_BINS = 256;
export const RANGE_MODES = ["auto", "percentile", "fixed"];

const JPEG_MAGIC = [0xff, 0xd8, 0xff];
const PNG_MAGIC = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];
const startsWith = (bytes, magic) => bytes.length >= magic.length && magic.every((b, i) => bytes[i] === b);

/**
 * Parses a frame: u32 header length (little-endian), the JSON header, the encoded image.
 * Returns {ok, value: {header, bytes (Uint8Array view), mime}}.
 */
export function parseFrame(buffer) {
  if (!(buffer instanceof ArrayBuffer)) return fail("binary frame is not an ArrayBuffer");
  if (buffer.byteLength < 4) return fail("binary frame shorter than its length field");
  const headerLength = new DataView(buffer).getUint32(0, true);
  if (headerLength === 0 || headerLength > MAX_FRAME_HEADER) return fail(`frame header length ${headerLength} out of range`);
  if (4 + headerLength >= buffer.byteLength) return fail("frame truncated: header length past the end");
  let header;
  try {
    header = JSON.parse(new TextDecoder("utf-8", { fatal: true }).decode(new Uint8Array(buffer, 4, headerLength)));
  } catch (e) {
    return fail(`frame header is not JSON: ${e.message}`);
  }
  if (!isObject(header)) return fail("frame header is not an object");
  if (!isCount(header.step)) return fail("frame header: step is not a count");
  for (const k of ["width", "height"])
    if (!(Number.isSafeInteger(header[k]) && header[k] >= 1 && header[k] <= MAX_IMAGE_DIM)) return fail(`frame header: bad ${k}`);
  if (header.format !== "jpeg" && header.format !== "png") return fail("frame header: format is neither jpeg nor png");
  for (const k of ["applied", "request", "dropped", "bytes"])
    if (header[k] !== undefined && !isCount(header[k])) return fail(`frame header: ${k} is not a count`);
  for (const k of ["time_s", "fps", "quality"])
    if (header[k] !== undefined && !isFiniteNumber(header[k])) return fail(`frame header: ${k} is not a number`);
  if (header.scale !== undefined && !(Number.isSafeInteger(header.scale) && header.scale >= 1 && header.scale <= 16))
    return fail("frame header: scale is not a small positive integer");
  if ((header.scale ?? 1) * Math.max(header.width, header.height) > MAX_IMAGE_DIM) return fail("frame header: scaled size too large");
  if (header.timings !== undefined) {
    if (!isObject(header.timings)) return fail("frame header: timings is not an object");
    for (const [k, v] of Object.entries(header.timings))
      if (!isFiniteNumber(v)) return fail(`frame header: timings.${k} is not a number`);
  }
  if (header.ranges !== undefined) {
    // The range each source was mapped to [0, 1] with (SI in `unit`, when given), how it was chosen,
    // and the factor from the simulation's own units to those of min and max.
    if (!Array.isArray(header.ranges) || header.ranges.length > 2) return fail("frame header: ranges is not a list of at most 2");
    for (const r of header.ranges) {
      if (!isObject(r) || typeof r.source !== "string" || !r.source || r.source.length > 128) return fail("frame header: a range has no source name");
      const unknown = Object.keys(r).find((k) => !RANGE_KEYS.includes(k));
      if (unknown !== undefined) return fail(`frame header: a range has an unknown key "${unknown.slice(0, 64)}"`);
      if (!isFiniteNumber(r.min) || !isFiniteNumber(r.max) || r.min > r.max) return fail("frame header: a range is not min <= max");
      if (r.unit !== undefined && (typeof r.unit !== "string" || r.unit.length > 16)) return fail("frame header: a range's unit is not a short string");
      if (r.mode !== undefined && !RANGE_MODES.includes(r.mode)) return fail("frame header: a range's mode is not auto, percentile or fixed");
      if (r.unit_si !== undefined && !(isFiniteNumber(r.unit_si) && r.unit_si > 0)) return fail("frame header: a range's unit_si is not a positive number");
      // Counts of the cells in each of n equal bins of [min, max] (the transfer function's x).
      if (r.histogram !== undefined && !(Array.isArray(r.histogram) && r.histogram.length <= MAX_HISTOGRAM_BINS &&
          r.histogram.every((c) => Number.isInteger(c) && c >= 0)))
        return fail(`frame header: a range's histogram is not a list of at most ${MAX_HISTOGRAM_BINS} counts`);
    }
  }
  const bytes = new Uint8Array(buffer, 4 + headerLength);
  const magic = header.format === "jpeg" ? JPEG_MAGIC : PNG_MAGIC;
  if (!startsWith(bytes, magic)) return fail(`frame bytes are not a ${header.format} file`);
  return ok({ header, bytes, mime: header.format === "jpeg" ? "image/jpeg" : "image/png" });
}

/**
 * A value for people: three significant digits (or `digits`, trailing zeros dropped), exponents as
 * 1.2e12, units with superscripts.
 */
export function formatValue(v, unit = "", digits = 3) {
  let text;
  if (v === 0) text = "0";
  else if (Math.abs(v) >= 1e-2 && Math.abs(v) < 1e4) text = String(Number(v.toPrecision(digits)));
  else text = v.toExponential(digits - 1).replace(/\.?0+e/, "e").replace("e+", "e");
  const u = formatUnit(unit);
  return u ? `${text} ${u}` : text;
}

/** A unit symbol with superscripts: C/m^3 → C/m³. */
export const formatUnit = (unit = "") => unit.replace("^2", "²").replace("^3", "³");

/**
 * The ranges of a frame as lines for the read-out, and the notice for sources that are one value
 * everywhere (their picture is empty: nothing varies to map to colour).
 */
export function describeRanges(header) {
  const lines = [], constant = [];
  for (const r of header.ranges ?? []) {
    const unit = r.unit ?? "";
    if (r.min === r.max) {
      lines.push(`${r.source} ${formatValue(r.min, unit)} everywhere`);
      constant.push(`${r.source} is ${formatValue(r.min, unit)} everywhere at step ${header.step}`);
    } else {
      lines.push(`${r.source} ${formatValue(r.min)} … ${formatValue(r.max, unit)}`);
    }
  }
  return { lines, notice: constant.join("; ") };
}

// --- client → server steering messages ------------------------------------------------------------

const clamp01 = (v) => Math.min(1, Math.max(0, v));
const finite3 = (v) => {
  if (!isVec(v, 3)) throw new Error("not 3 finite numbers");
  return v.map((x) => Math.fround(x));
};

/** The messages of PROTOCOL §2 the client sends, each one JSON-ready object. */
export const Msg = {
  cameraPosition: (p) => ({ type: "CameraPosition", value: finite3(p) }),
  cameraFocalPoint: (p) => ({ type: "CameraFocalPoint", value: finite3(p) }),
  weighting: (w) => ({ type: "Weighting", value: clamp01(w) }),
  isoValue: (v) => ({ type: "IsoSurfaceValue", value: clamp01(v) }),
  background: (rgb) => ({ type: "BackgroundColor", value: rgb.map(clamp01) }),
  clipping: (c) => {
    const v = c.map(clamp01);
    for (let i = 0; i < 3; ++i) if (v[i] > v[i + 3]) v[i] = v[i + 3];
    return { type: "Clipping", value: v };
  },
  dataSourceA: (name) => ({ type: "DataSourceA", value: String(name) }),
  dataSourceB: (name) => ({ type: "DataSourceB", value: name ? String(name) : "" }),
  mode: (mode) => ({
    type: { alpha: "CompositingModeAlphaBlend", iso: "CompositingModeIsoSurface", mip: "CompositingModeMIP" }[mode],
  }),
  pause: () => ({ type: "SimPause" }),
  play: () => ({ type: "SimPlay" }),
  pngWriter: (on) => ({ type: on ? "PngWriterOn" : "PngWriterOff" }),
  sceneUpdate: (doc) => ({ type: "SceneUpdate", value: doc }),
  requestDataSources: () => ({ type: "RequestDataSources" }),
  requestImage: (format) => ({ type: "RequestImage", value: { format } }),
  quality: (quality, adaptive) => ({ type: "Quality", value: { quality: Math.round(Math.min(100, Math.max(1, quality))), adaptive: !!adaptive } }),
};

/** Every message a client sends is answered by exactly one Ack or Error (§2), in order. */
export const ANSWERED = (type) => type !== "Error";

/** Mode of a SceneState value, for messages like CompositingModeMIP. */
export const MODES = ["alpha", "iso", "mip"];
