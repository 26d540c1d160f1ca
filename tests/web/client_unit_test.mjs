#!/usr/bin/env node
// The browser client's logic without a browser (Node): what it accepts from the server, the
// messages it builds, the camera model, the erf opacity, the colormaps (which must be the
// renderer's, src/core/colormaps.cpp), the legend's ticks and model, the range control's
// messages, the box outline's projection and the axes, the opacity control points, the histogram,
// ParaView presets and the panels' places. Exit 0 pass, 1 fail.

import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import test from "node:test";

import { parseText, parseFrame, checkScene, checkRange, Msg, describeRanges, formatValue } from "../../web/js/protocol.js";
import { orbit, pan, zoom, defaultCamera, length, sub, dot, normalize } from "../../web/js/camera.js";
import { erf, erfOpacity, describe, opacityAt, parsePreset, pointsOf, histogramBars, curveGeometry } from "../../web/js/transfer.js";
import { boxCorners, BOX_EDGES, projector, projectBox, triadAxes, letterbox } from "../../web/js/orientation.js";
import { insertPoint, movePoint, removePoint, pickPoint, simplify, editablePoints, validPoints, opacityDocument, pointsValue, MAX_POINTS, MIN_GAP } from "../../web/js/opacity.js";
import { clampPosition, parsePlaces } from "../../web/js/panels.js";
import { COLORMAP_NAMES, colormapColor } from "../../web/js/colormaps.js";
import { checkEntry } from "../../web/js/gallery.js";
import { niceTicks, tickLabel, legendModel, visibleSources, rangeEntry } from "../../web/js/legend.js";
import { rangeState, percentileRange, fixedRange, lockRange, rangeUpdate, parseField, fieldText } from "../../web/js/range.js";

const root = join(dirname(fileURLToPath(import.meta.url)), "../..");

function frame(header, bytes = [0xff, 0xd8, 0xff, 0xe0, 1, 2, 3]) {
  const h = new TextEncoder().encode(typeof header === "string" ? header : JSON.stringify(header));
  const buf = new ArrayBuffer(4 + h.length + bytes.length);
  new DataView(buf).setUint32(0, h.length, true);
  new Uint8Array(buf, 4).set(h);
  new Uint8Array(buf, 4 + h.length).set(bytes);
  return buf;
}
const goodHeader = { step: 12, width: 64, height: 32, format: "jpeg", applied: 3, timings: { render_ms: 1.5 }, fps: 10 };

test("frames: a good one parses", () => {
  const r = parseFrame(frame(goodHeader));
  assert.ok(r.ok, r.error);
  assert.equal(r.value.header.step, 12);
  assert.equal(r.value.mime, "image/jpeg");
  assert.equal(r.value.bytes.length, 7);
});

test("frames: the ranges a frame was rendered with, and a constant source said in words", () => {
  const ranges = [
    { source: "E_magnitude", min: 0, max: 1.234e12, unit: "V/m" },
    { source: "charge_density", min: 0, max: 0, unit: "C/m^3" },
  ];
  const r = parseFrame(frame({ ...goodHeader, ranges }));
  assert.ok(r.ok, r.error);
  const d = describeRanges(r.value.header);
  assert.deepEqual(d.lines, ["E_magnitude 0 … 1.23e12 V/m", "charge_density 0 C/m³ everywhere"]);
  assert.equal(d.notice, "charge_density is 0 C/m³ everywhere at step 12");
  assert.equal(describeRanges({ step: 1, ranges: [ranges[0]] }).notice, "");
  assert.equal(formatValue(-3.5e-7, "T"), "-3.5e-7 T");
  assert.equal(formatValue(12.345), "12.3");
  for (const bad of [[{ source: "E", min: 2, max: 1 }], [{ min: 0, max: 1 }], [{ source: "E", min: 0, max: "1" }], [1, 2, 3], "x"])
    assert.equal(parseFrame(frame({ ...goodHeader, ranges: bad })).ok, false, JSON.stringify(bad));
});

test("frames: malformed ones are refused with a reason, never thrown", () => {
  const cases = {
    empty: new ArrayBuffer(0),
    "short length": new ArrayBuffer(3),
    "zero header": frame(""),
    "huge header length": (() => { const b = frame(goodHeader); new DataView(b).setUint32(0, 0xffffffff, true); return b; })(),
    "header past the end": (() => { const b = frame(goodHeader); new DataView(b).setUint32(0, b.byteLength, true); return b; })(),
    "not JSON": frame("{step: 1"),
    "not an object": frame("[1, 2]"),
    "negative step": frame({ ...goodHeader, step: -1 }),
    "fractional step": frame({ ...goodHeader, step: 1.5 }),
    "string step": frame({ ...goodHeader, step: "12" }),
    "zero width": frame({ ...goodHeader, width: 0 }),
    "huge height": frame({ ...goodHeader, height: 1e9 }),
    "unknown format": frame({ ...goodHeader, format: "gif" }),
    "bad scale": frame({ ...goodHeader, scale: 0 }),
    "fractional scale": frame({ ...goodHeader, scale: 1.5 }),
    "bad timing": frame({ ...goodHeader, timings: { render_ms: "fast" } }),
    "no image bytes": frame(goodHeader, []),
    "png header, jpeg bytes": frame({ ...goodHeader, format: "png" }),
    "not an ArrayBuffer": "hello",
  };
  for (const [name, input] of Object.entries(cases)) {
    const r = parseFrame(input);
    assert.equal(r.ok, false, `${name} was accepted`);
    assert.equal(typeof r.error, "string");
  }
});

test("text messages: the server's messages parse", () => {
  const good = [
    { type: "Simulation", value: { name: "lwfa", width: 320, height: 240, sources: ["E_magnitude"], area: [0, 0, 0, 1, 2, 1] } },
    { type: "SceneState", value: { camera: { position: [1, 2, 3], focus: [0, 0, 0], up: [0, 1, 0] }, mode: "mip", sources: [{ name: "E", transfer_function: { colormap: "viridis", opacity: { erf: { slope: 5 } } } }] } },
    { type: "SimState", value: { paused: true, png_writer: false, step: 7, finished: false } },
    { type: "AvailableDataSource", value: "J_magnitude" },
    { type: "Ack", seq: 57 },
    { type: "Error", message: "Weighting: value must hold numbers" },
    { type: "Closed", message: "the simulation ended" },
  ];
  for (const m of good) {
    const r = parseText(JSON.stringify(m));
    assert.ok(r.ok, `${m.type}: ${r.error}`);
  }
});

test("text messages: malformed ones are refused", () => {
  const bad = [
    "", "not json", "[]", "null", '"text"', "{}", '{"type": 5}', '{"type": "Bogus"}',
    '{"type": "Simulation", "value": {"name": "", "width": 1, "height": 1}}',
    '{"type": "Simulation", "value": {"name": "a", "width": -1, "height": 1}}',
    '{"type": "Simulation", "value": {"name": "a", "width": 1, "height": 1, "area": [1, 2]}}',
    '{"type": "SceneState", "value": []}',
    '{"type": "SceneState", "value": {"camera": {"position": [1, 2]}}}',
    '{"type": "SceneState", "value": {"mode": "volume"}}',
    '{"type": "SceneState", "value": {"weight_a": 2}}',
    '{"type": "SceneState", "value": {"background": [0, 0, "black"]}}',
    '{"type": "SceneState", "value": {"sources": [{}, {}, {}]}}',
    '{"type": "SceneState", "value": {"sources": [{"transfer_function": {"opacity": {"erf": {"slope": "steep"}}}}]}}',
    '{"type": "SceneState", "value": {"clip": {"min": [0, 0, 2]}}}',
    '{"type": "SimState", "value": {"paused": "yes"}}',
    '{"type": "SimState", "value": {"step": -3}}',
    '{"type": "AvailableDataSource", "value": ""}',
    '{"type": "Ack", "seq": -1}',
    '{"type": "Ack"}',
    '{"type": "Error", "message": 3}',
  ];
  for (const text of bad) assert.equal(parseText(text).ok, false, `accepted ${text}`);
  assert.equal(parseText("x".repeat((1 << 20) + 1)).ok, false, "accepted an over-long text frame");
});

test("outgoing messages have the protocol's shapes", () => {
  assert.deepEqual(Msg.cameraPosition([1, 2, 3]), { type: "CameraPosition", value: [1, 2, 3] });
  assert.throws(() => Msg.cameraPosition([1, NaN, 3]));
  assert.deepEqual(Msg.weighting(1.5), { type: "Weighting", value: 1 });
  assert.deepEqual(Msg.clipping([0.5, 0, 0, 0.25, 1, 1]).value, [0.25, 0, 0, 0.25, 1, 1]);
  assert.deepEqual(Msg.mode("iso"), { type: "CompositingModeIsoSurface" });
  assert.deepEqual(Msg.mode("mip"), { type: "CompositingModeMIP" });
  assert.deepEqual(Msg.mode("alpha"), { type: "CompositingModeAlphaBlend" });
  assert.deepEqual(Msg.dataSourceB(""), { type: "DataSourceB", value: "" });
  assert.deepEqual(Msg.pngWriter(true), { type: "PngWriterOn" });
  assert.deepEqual(Msg.requestImage("png"), { type: "RequestImage", value: { format: "png" } });
  assert.deepEqual(Msg.quality(120, true), { type: "Quality", value: { quality: 100, adaptive: true } });
  // A transfer function the client sends is a scene document the scene check accepts.
  const tf = { colormap: "viridis", reverse: false, opacity: { erf: { slope: 5, offset_x: 0.5, offset_y: 0.5 } } };
  assert.equal(checkScene({ sources: [{ transfer_function: tf }] }), null);
});

test("camera: orbit keeps the distance and stops short of the poles", () => {
  const c = { position: [0, 0, 5], focus: [0, 0, 0], up: [0, 1, 0], fov_y_deg: 45 };
  const o = orbit(c, 0.7, 0.3);
  assert.ok(Math.abs(length(sub(o.position, o.focus)) - 5) < 1e-9);
  assert.ok(o.position[0] !== 0 && o.position[1] > 0);
  const top = orbit(c, 0, 10);  // far past the pole
  const angle = Math.acos(dot(normalize(sub(top.position, top.focus)), [0, 1, 0]));
  assert.ok(angle > 0.05 - 1e-9 && angle < 0.06, `polar angle ${angle}`);
  const back = orbit(orbit(c, 0.4, 0), -0.4, 0);
  for (let i = 0; i < 3; ++i) assert.ok(Math.abs(back.position[i] - c.position[i]) < 1e-9);
});

test("camera: pan moves position and focus together, zoom stays in its limits", () => {
  const c = { position: [0, 0, 5], focus: [0, 0, 0], up: [0, 1, 0], fov_y_deg: 45 };
  const p = pan(c, 10, 0, 100);
  assert.deepEqual(sub(p.position, p.focus), [0, 0, 5]);
  assert.ok(p.focus[0] < 0, "dragging right moves the scene right: the camera goes left");
  assert.ok(Math.abs(length(sub(zoom(c, 0.5).position, c.focus)) - 2.5) < 1e-9);
  assert.ok(Math.abs(length(sub(zoom(c, 1e-9, 1).position, c.focus)) - 1) < 1e-9);
  assert.ok(Math.abs(length(sub(zoom(c, 1e9, 0, 20).position, c.focus)) - 20) < 1e-9);
});

test("camera: the default view frames the box like the renderer's", () => {
  const cam = defaultCamera([0, 0, 0, 1, 4, 1], 320, 240, 45);
  assert.deepEqual(cam.focus, [0.5, 2, 0.5]);
  assert.deepEqual(cam.up, [0, 0, 1], "the longest axis (y) across the image, z up");
  const d = normalize(sub(cam.position, cam.focus));
  assert.ok(d[0] > d[2] && d[2] > d[1] && d[1] > 0, `direction ${d}`);
});

test("erf and the erf opacity (docs/SCENE.md)", () => {
  const table = [[0, 0], [0.1, 0.1124629160], [0.5, 0.5204998778], [1, 0.8427007929], [2, 0.9953222650], [-0.7, -0.6778011938]];
  for (const [x, want] of table) assert.ok(Math.abs(erf(x) - want) < 2e-7, `erf(${x}) = ${erf(x)}`);
  const p = { slope: 5, offset_x: 0.5, offset_y: 0.5 };
  assert.ok(Math.abs(erfOpacity(p, 0.5) - 0.5) < 1e-12);
  assert.equal(erfOpacity({ slope: 5, offset_x: 0.5, offset_y: 1 }, 1), 1, "clamped to 1");
  assert.equal(erfOpacity({ slope: 5, offset_x: 0.5, offset_y: -1 }, 1), 0, "clamped to 0");
  const d = describe({ colormap: "temperature", opacity: { points: [[0, 0], [1, 0.8]] } });
  assert.equal(d.colour.name, "temperature");
  assert.ok(Math.abs(opacityAt(d, 0.5) - 0.4) < 1e-12);
  const t = describe({ table: [[0, 0, 0, 0], [1, 1, 1, 1]] });
  assert.equal(t.colour.kind, "points");
});

test("colormaps are the renderer's (src/core/colormaps.cpp)", () => {
  const src = readFileSync(join(root, "src/core/colormaps.cpp"), "utf8");
  const arrays = {};
  for (const m of src.matchAll(/constexpr Stop (k\w+)\[\] = \{([\s\S]*?)\};/g)) {
    arrays[m[1]] = [...m[2].matchAll(/\{\s*(at\((\d+)\)|([0-9.]+)f)\s*,\s*0x([0-9A-Fa-f]{6})\s*\}/g)].map((s) => [
      s[2] !== undefined ? Number(s[2]) / 255 : Number(s[3]), parseInt(s[4], 16)]);
  }
  const names = [...src.matchAll(/named\("([\w-]+)", (k\w+)\)/g)].map((m) => [m[1], m[2]]);
  assert.deepEqual(names.map(([n]) => n), [...COLORMAP_NAMES], "the same names in the same order");
  for (const [name, array] of names) {
    for (const [x, rgb] of arrays[array]) {
      const want = [(rgb >> 16) & 255, (rgb >> 8) & 255, rgb & 255];
      const got = colormapColor(name, x).map((c) => Math.round(c * 255));
      assert.deepEqual(got, want, `${name} at ${x}`);
    }
  }
  assert.equal(colormapColor("nope", 0.5), null);
  assert.deepEqual(colormapColor("grayscale", 0.25, true).map((c) => Math.round(c * 100)), [75, 75, 75]);
});

test("gallery entries are checked", () => {
  assert.equal(checkEntry(null), null);
  assert.equal(checkEntry({ name: "" }), null);
  const e = checkEntry({ name: "lwfa", width: 320, height: -1, step: 3, state: "weird", viewers: 2, sources: ["E", 3] });
  assert.deepEqual(e, { name: "lwfa", width: 320, height: null, step: 3, state: "unknown", viewers: 2, sources: ["E"] });
  assert.equal(checkEntry({ name: "crashed", state: "lost" }).state, "lost");
});

// --- the legend and the range control ------------------------------------------------------------

test("frames: a range's mode and unit_si are checked, and may be left out (older simulations)", () => {
  const entry = { source: "E_magnitude", min: 0, max: 7.3e9, unit: "V/m" };
  for (const extra of [{}, { mode: "auto" }, { mode: "percentile", unit_si: 1.7e12 }, { mode: "fixed", unit_si: 1 }, { unit_si: 1e-30 }]) {
    const r = parseFrame(frame({ ...goodHeader, ranges: [{ ...entry, ...extra }] }));
    assert.ok(r.ok, `${JSON.stringify(extra)}: ${r.error}`);
  }
  for (const extra of [{ mode: "locked" }, { mode: "" }, { mode: 1 }, { unit_si: 0 }, { unit_si: -1 }, { unit_si: "1" }, { unit_si: null }, { lo: 0.01 }]) {
    const r = parseFrame(frame({ ...goodHeader, ranges: [{ ...entry, ...extra }] }));
    assert.equal(r.ok, false, `accepted ${JSON.stringify(extra)}`);
    assert.match(r.error, /range/);
  }
  // JSON has no infinity: 1e999 parses as Infinity and is refused like any non-finite factor.
  assert.equal(parseFrame(frame(`{"step": 1, "width": 4, "height": 4, "format": "jpeg", "ranges": [{"source": "E", "min": 0, "max": 1, "unit_si": 1e999}]}`)).ok, false);
});

test("scene ranges: auto, [min, max] and percentiles are accepted; anything else is refused", () => {
  for (const r of ["auto", [0, 5], [-1e30, 1e30], { percentile: [0.01, 99.99] }, { percentile: [0, 100] }])
    assert.equal(checkRange(r), null, JSON.stringify(r));
  for (const r of ["Auto", "percentile", [5, 5], [5, 0], [0], [0, "1"], [0, 1e39], { percentile: [50, 50] }, { percentile: [60, 40] },
    { percentile: [-1, 50] }, { percentile: [0, 101] }, { percentile: [0, 50], lo: 1 }, { percentile: 5 }, {}, null, 3])
    assert.notEqual(checkRange(r), null, `accepted ${JSON.stringify(r)}`);
  // In the SceneState: the percentile form is valid, a broken one refuses the whole message.
  assert.ok(parseText(JSON.stringify({ type: "SceneState", value: { sources: [{ name: "E", range: { percentile: [0.01, 99.99] } }] } })).ok);
  assert.ok(parseText(JSON.stringify({ type: "SceneState", value: { sources: [{ name: "E", range: "auto" }, { name: "B", range: [0, 2] }] } })).ok);
  assert.equal(parseText(JSON.stringify({ type: "SceneState", value: { sources: [{ name: "E", range: { percentile: [99, 1] } }] } })).ok, false);
});

test("legend ticks: 4 to 6 nice numbers inside the range, labelled with the digits they need", () => {
  const cases = [
    [0, 7.3e9, [0, 2e9, 4e9, 6e9], ["0", "2e9", "4e9", "6e9"]],
    [0, 1.234e12, [0, 2.5e11, 5e11, 7.5e11, 1e12], ["0", "2.5e11", "5e11", "7.5e11", "1e12"]],
    [-3.2e-7, 5.1e-7, [-2e-7, 0, 2e-7, 4e-7], ["-2e-7", "0", "2e-7", "4e-7"]],
    [0.1 + 0.2, 1, [0.4, 0.6, 0.8, 1], ["0.4", "0.6", "0.8", "1"]],
    [12, 13.7, [12, 12.5, 13, 13.5], ["12", "12.5", "13", "13.5"]],
  ];
  for (const [min, max, values, labels] of cases) {
    const t = niceTicks(min, max);
    assert.deepEqual(t.values, values, `${min}…${max}`);
    assert.deepEqual(t.values.map((v) => tickLabel(v, t.place)), labels, `${min}…${max}`);
  }
  // 1000.5 … 1003.7: three significant digits would print 1000 for every tick.
  const narrow = niceTicks(1000.5, 1003.7);
  assert.deepEqual(narrow.values.map((v) => tickLabel(v, narrow.place)), ["1000.5", "1001.25", "1002", "1002.75", "1003.5"]);
  // Over ranges of every size and sign: 4–6 ticks, inside, equally spaced, distinct labels that read back.
  let seed = 12345;
  const random = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
  for (let i = 0; i < 20000; ++i) {
    const min = (random() - 0.3) * 10 ** (random() * 40 - 20);
    const max = min + Math.max(Math.abs(min), 1e-30) * 10 ** (random() * 8 - 4) * (random() + 1e-3);
    if (!(max > min)) continue;
    const t = niceTicks(min, max), span = max - min;
    assert.ok(t.values.length >= 4 && t.values.length <= 6, `${t.values.length} ticks for ${min}…${max}`);
    for (const v of t.values) assert.ok(v >= min - 1e-9 * span && v <= max + 1e-9 * span, `tick ${v} outside ${min}…${max}`);
    for (let k = 1; k < t.values.length; ++k) assert.ok(Math.abs(t.values[k] - t.values[k - 1] - t.step) <= 1e-6 * t.step, `uneven ticks ${t.values}`);
    const labels = t.values.map((v) => tickLabel(v, t.place));
    assert.equal(new Set(labels).size, labels.length, `repeated labels ${labels}`);
    labels.forEach((l, k) => assert.ok(Math.abs(Number(l) - t.values[k]) <= 1e-9 * Math.max(Math.abs(t.values[k]), t.step), `label ${l} for ${t.values[k]}`));
  }
  for (const [min, max] of [[1, 1], [2, 1], [0, Infinity], [NaN, 1]]) assert.deepEqual(niceTicks(min, max).values, [], `${min}…${max}`);
});

test("legend model: one legend per source in the picture, from the frame's ranges and the scene's transfer functions", () => {
  const tfA = { colormap: "red-green", opacity: { points: [[0, 0], [0.12, 0], [1, 0.6]] } };
  const tfB = { colormap: "temperature", opacity: 0.5 };
  const scene = {
    weight_a: 0.5,
    sources: [{ name: "E_magnitude", range: { percentile: [0.01, 99.99] }, transfer_function: tfA }, { name: "charge_density", range: "auto", transfer_function: tfB }],
  };
  const header = {
    step: 24,
    ranges: [
      { source: "E_magnitude", min: 0, max: 7.3e9, unit: "V/m", mode: "percentile", unit_si: 1.7e12 },
      { source: "charge_density", min: 0, max: 0, unit: "C/m^3", mode: "auto", unit_si: 3e4 },
    ],
  };
  const [a, b] = legendModel(header, scene);
  assert.equal(a.letter, "A");
  assert.equal(a.unit, "V/m");
  assert.equal(a.how, "percentile 0.01–99.99 %");
  assert.equal(a.constant, "");
  assert.deepEqual(a.ticks.map((t) => t.label), ["0", "2e9", "4e9", "6e9"]);
  assert.ok(Math.abs(a.ticks[1].at - 2 / 7.3) < 1e-12, "a tick sits where its value is on the bar");
  assert.equal(a.tf, tfA);
  assert.equal(b.constant, "charge_density = 0 C/m³ everywhere");
  assert.deepEqual(b.ticks, []);
  assert.equal(b.how, "auto (min–max)");
  // The weight decides which sources the picture shows; one source is drawn whatever the weight.
  assert.deepEqual(visibleSources({ ...scene, weight_a: 1 }), [0]);
  assert.deepEqual(visibleSources({ ...scene, weight_a: 0 }), [1]);
  assert.deepEqual(visibleSources({ weight_a: 0, sources: [scene.sources[0]] }), [0]);
  assert.deepEqual(visibleSources({}), []);
  assert.deepEqual(legendModel(header, { ...scene, weight_a: 1 }).map((e) => e.source), ["E_magnitude"]);
  // An older frame (no mode, no unit_si) reads as auto; fixed says "locked" only for the range this
  // client locked (in the simulation's units: the shown values over unit_si).
  const old = { step: 1, ranges: [{ source: "E_magnitude", min: 1, max: 3, unit: "" }, header.ranges[1]] };
  assert.equal(legendModel(old, scene)[0].how, "auto (min–max)");
  assert.equal(legendModel(old, scene)[0].unit, "");
  const fixed = { step: 1, ranges: [{ ...header.ranges[0], mode: "fixed" }, header.ranges[1]] };
  assert.equal(legendModel(fixed, scene)[0].how, "fixed");
  const raw = [0, 7.3e9 / 1.7e12].map(Math.fround);
  assert.equal(legendModel(fixed, scene, [raw, null])[0].how, "locked");
  assert.equal(legendModel(fixed, scene, [[0, 1], null])[0].how, "fixed");
  // The key changes with what the legend shows, not with the frame.
  assert.equal(legendModel({ ...header, step: 99 }, scene)[0].key, a.key);
  assert.notEqual(legendModel(fixed, scene)[0].key, a.key);
  assert.notEqual(legendModel(header, { ...scene, sources: [{ ...scene.sources[0], transfer_function: tfB }, scene.sources[1]] })[0].key, a.key);
  // A source whose range the frame left out (not finite) is found by name, or has no legend.
  const onlyB = { step: 1, ranges: [header.ranges[1]] };
  assert.equal(rangeEntry(onlyB, scene, 0), null);
  assert.equal(rangeEntry(onlyB, scene, 1), header.ranges[1]);
  assert.deepEqual(legendModel(onlyB, scene).map((e) => e.letter), ["B"]);
});

test("range control: scene ranges shown, typed ranges checked, SceneUpdates built for source A and B", () => {
  assert.deepEqual(rangeState(undefined), { mode: "percentile", lo: 0.01, hi: 99.99 }, "the default");
  assert.deepEqual(rangeState({ percentile: [1, 99] }), { mode: "percentile", lo: 1, hi: 99 });
  assert.deepEqual(rangeState("auto"), { mode: "auto" });
  assert.deepEqual(rangeState([0.5, 2]), { mode: "fixed", min: 0.5, max: 2 });

  assert.deepEqual(percentileRange(0.01, 99.99), { ok: true, value: { percentile: [0.01, 99.99] } });
  assert.deepEqual(percentileRange(0, 100).value, { percentile: [0, 100] });
  for (const [lo, hi, field] of [[50, 50, "hi"], [60, 40, "hi"], [-1, 50, "lo"], [0, 100.5, "hi"], [NaN, 50, "lo"], [0, Infinity, "hi"]]) {
    const r = percentileRange(lo, hi);
    assert.equal(r.ok, false, `accepted ${lo}, ${hi}`);
    assert.equal(r.field, field, `${lo}, ${hi}`);
    assert.equal(typeof r.error, "string");
  }
  // Fixed: typed in the unit shown, sent in the simulation's (divided by unit_si), single precision.
  const f = fixedRange(0, 3.4e9, 1.7e12);
  assert.ok(f.ok);
  assert.deepEqual(f.value, [0, Math.fround(3.4e9 / 1.7e12)]);
  assert.equal(checkRange(f.value), null, "what is sent passes the scene's check");
  for (const [min, max, unitSi] of [[1, 1, 1], [2, 1, 1], [NaN, 1, 1], [0, 1e39, 1], [0, 1, 0], [1, 1 + 1e-9, 1]])
    assert.equal(fixedRange(min, max, unitSi).ok, false, `accepted ${min}, ${max} / ${unitSi}`);
  assert.ok(Number.isNaN(parseField("")), "an empty field is not 0");
  assert.ok(Number.isNaN(parseField("  ")));
  assert.equal(parseField("7.3e9"), 7.3e9);
  // Lock: the frame's range in the simulation's units.
  const entry = { source: "E_magnitude", min: 1e9, max: 7.3e9, unit: "V/m", mode: "percentile", unit_si: 1.7e12 };
  assert.deepEqual(lockRange(entry).value, [Math.fround(1e9 / 1.7e12), Math.fround(7.3e9 / 1.7e12)]);
  assert.deepEqual(lockRange({ ...entry, unit_si: undefined }).value, [1e9, Math.fround(7.3e9)], "unit_si defaults to 1");
  assert.equal(lockRange({ ...entry, min: 0, max: 0 }).ok, false, "a constant source has no range to lock");
  assert.equal(lockRange(null).ok, false);
  // Source A is entry 0; source B is entry 1 behind an empty entry that leaves A as it is.
  assert.deepEqual(Msg.sceneUpdate(rangeUpdate(0, { percentile: [0.01, 99.99] })), { type: "SceneUpdate", value: { sources: [{ range: { percentile: [0.01, 99.99] } }] } });
  assert.deepEqual(rangeUpdate(1, [0, 5]), { sources: [{}, { range: [0, 5] }] });
  assert.deepEqual(rangeUpdate(0, "auto"), { sources: [{ range: "auto" }] });
  assert.throws(() => rangeUpdate(0, [5, 0]));
  assert.equal(checkScene(rangeUpdate(1, { percentile: [1, 2] })), null);
  // Fields show single precision's digits, in a form a number input takes.
  assert.equal(fieldText(7.3e9), "7.3e9");
  assert.equal(fieldText(0.01), "0.01");
  assert.equal(fieldText(Math.fround(99.99)), "99.99");
  assert.equal(fieldText(1234.5678), "1234.568");
  assert.equal(fieldText(0), "0");
  assert.equal(fieldText(NaN), "");
});

// --- orientation: the box's outline and the axes -------------------------------------------------

// The renderer's ray through continuous image point (u, v) (src/core/camera.h camera_ray with
// px + 0.5 = u): written out again here, so that the client's projection is checked against it.
function rendererRay(c, width, height, u, v) {
  const f = normalize(sub(c.focus, c.position));
  const r = normalize([f[1] * c.up[2] - f[2] * c.up[1], f[2] * c.up[0] - f[0] * c.up[2], f[0] * c.up[1] - f[1] * c.up[0]]);
  const up = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]];
  const t = Math.tan((c.fov_y_deg * Math.PI) / 360), aspect = width / height;
  const sx = (2 * u) / width - 1, sy = 1 - (2 * v) / height;
  return normalize([0, 1, 2].map((k) => f[k] + r[k] * sx * t * aspect + up[k] * sy * t));
}

test("orientation: the box's corners project where the renderer's rays through them go", () => {
  // A known camera: on +z, looking at the origin, y up, 90° (tan of the half angle 1), 200 × 100.
  const c = { position: [0, 0, 5], focus: [0, 0, 0], up: [0, 1, 0], fov_y_deg: 90 };
  const p = projector(c, 200, 100).project([1, 1, 0]);
  assert.ok(Math.abs(p.u - 110) < 1e-9 && Math.abs(p.v - 40) < 1e-9 && Math.abs(p.depth - 5) < 1e-12, JSON.stringify(p));
  const centre = projector(c, 200, 100).project([0, 0, 0]);
  assert.deepEqual([centre.u, centre.v], [100, 50], "the focus is at the image's centre");
  // An oblique camera and a box off the origin: the ray through each corner's image point hits it.
  const area = [0, 0, 0, 8e-6, 12.8e-6, 8e-6];
  const cams = [defaultCamera(area, 480, 360, 45), { position: [3e-5, -1e-5, 2e-5], focus: [4e-6, 6e-6, 4e-6], up: [0, 0, 1], fov_y_deg: 30 }];
  for (const cam of cams) {
    const proj = projector(cam, 480, 360);
    for (const corner of boxCorners(area)) {
      const q = proj.project(corner);
      const ray = rendererRay(cam, 480, 360, q.u, q.v);
      const want = normalize(sub(corner, cam.position));
      assert.ok(ray.every((v, k) => Math.abs(v - want[k]) < 1e-9), `corner ${corner}: ray ${ray}, want ${want}`);
    }
  }
  // The default view frames the box like the renderer's: its corners fill 90 % of the half image.
  const cam = cams[0], proj = projector(cam, 480, 360);
  const reach = Math.max(...boxCorners(area).map((k) => { const q = proj.project(k); return Math.max(Math.abs(q.u / 240 - 1), Math.abs(q.v / 180 - 1)); }));
  assert.ok(Math.abs(reach - 0.9) < 1e-6, `reach ${reach}`);
});

test("orientation: 12 edges, the ones behind the volume marked hidden, cut at the camera", () => {
  assert.equal(BOX_EDGES.length, 12);
  assert.equal(new Set(BOX_EDGES.map((e) => e.join())).size, 12);
  for (const [i, j] of BOX_EDGES) assert.ok([1, 2, 4].includes(i ^ j) && i < j);
  const unit = [0, 0, 0, 1, 1, 1];
  // Straight on from +z: only the near face's 4 edges are seen; the far face and the sides are behind.
  const front = projectBox({ position: [0.5, 0.5, 5], focus: [0.5, 0.5, 0.5], up: [0, 1, 0], fov_y_deg: 45 }, unit, 100, 100);
  assert.equal(front.length, 12);
  assert.equal(front.filter((e) => !e.hidden).length, 4);
  // Obliquely from the +x+y+z side: the 3 edges at the corner (0, 0, 0) are behind.
  const oblique = projectBox({ position: [3, 4, 5], focus: [0.5, 0.5, 0.5], up: [0, 0, 1], fov_y_deg: 45 }, unit, 100, 100);
  assert.equal(oblique.filter((e) => e.hidden).length, 3);
  // From inside the box: edges behind the camera are left out, the others cut at its near plane.
  const inside = projectBox({ position: [0.5, 0.5, 0.5], focus: [0.5, 0.5, 0], up: [0, 1, 0], fov_y_deg: 90 }, unit, 100, 100);
  assert.ok(inside.length >= 4 && inside.length < 12, `${inside.length} edges`);
  for (const e of inside) for (const q of [e.a, e.b]) assert.ok(Number.isFinite(q.u) && Number.isFinite(q.v));
  // Orthographic: the image spans ortho_height; depth does not shrink anything.
  const ortho = projector({ position: [0, 0, 5], focus: [0, 0, 0], up: [0, 1, 0], projection: "orthographic", ortho_height: 4 }, 200, 100);
  const q = ortho.project([1, 1, -3]);
  assert.ok(Math.abs(q.u - 125) < 1e-9 && Math.abs(q.v - 25) < 1e-9, JSON.stringify(q));
});

test("orientation: the axes turn with the camera, the nearest drawn last; the image's letterbox", () => {
  const down = triadAxes({ position: [0, 0, 5], focus: [0, 0, 0], up: [0, 1, 0] });
  const by = Object.fromEntries(down.map((a) => [a.label, a]));
  assert.ok(Math.abs(by.x.dx - 1) < 1e-12 && Math.abs(by.x.dy) < 1e-12, "x to the right");
  assert.ok(Math.abs(by.y.dy + 1) < 1e-12 && Math.abs(by.y.dx) < 1e-12, "y up (screen y grows down)");
  assert.ok(Math.abs(by.z.depth + 1) < 1e-12 && Math.hypot(by.z.dx, by.z.dy) < 1e-12, "z at the viewer");
  assert.equal(down[2].label, "z", "the axis nearest the viewer is drawn last");
  // x red, y green, z blue: each colour's own channel leads.
  for (const [label, channel] of [["x", 0], ["y", 1], ["z", 2]]) {
    const rgb = [1, 3, 5].map((k) => parseInt(by[label].colour.slice(k, k + 2), 16));
    assert.equal(rgb.indexOf(Math.max(...rgb)), channel, `${label}: ${by[label].colour}`);
  }
  const side = Object.fromEntries(triadAxes({ position: [5, 0, 0], focus: [0, 0, 0], up: [0, 0, 1] }).map((a) => [a.label, a]));
  assert.ok(Math.abs(side.y.dx - 1) < 1e-12 && Math.abs(side.z.dy + 1) < 1e-12, "from +x with z up: y to the right, z up");
  assert.deepEqual(letterbox(480, 360, 1280, 800), { scale: 800 / 360, x: (1280 - 480 * (800 / 360)) / 2, y: 0 });
  assert.deepEqual(letterbox(400, 100, 200, 200), { scale: 0.5, x: 0, y: 75 });
});

// --- the opacity curve's control points ------------------------------------------------------------

test("opacity points: insert, move and delete keep x strictly increasing within [0, 1]", () => {
  const start = [[0, 0], [1, 1]];
  const a = insertPoint(start, 0.3, 0.8);
  assert.deepEqual(a, { points: [[0, 0], [0.3, 0.8], [1, 1]], index: 1 });
  assert.deepEqual(start, [[0, 0], [1, 1]], "the list given is not changed");
  assert.deepEqual(insertPoint(a.points, -1, 2), { points: [[0, 0], [0.3, 0.8], [1, 1]], index: -1 }, "at x = 0 there is a point already");
  assert.equal(insertPoint(a.points, 0.3 + MIN_GAP / 2, 0).index, -1, "too close to a point");
  assert.deepEqual(insertPoint(a.points, 0.7, 1.5).points[2], [0.7, 1], "a clamped to 1");
  // Moving stops short of the neighbours, and keeps a in [0, 1].
  const right = movePoint(a.points, 1, 5, -1)[1];
  assert.ok(right[0] < 1 && right[0] >= 1 - MIN_GAP - 1e-4 && right[1] === 0, `${right}`);
  const left = movePoint(a.points, 1, -5, 0.5)[1];
  assert.ok(left[0] > 0 && left[0] <= MIN_GAP + 1e-4, `${left}`);
  assert.deepEqual(movePoint(a.points, 0, 0.2, 0.4)[0], [0.2, 0.4], "an end point may move inwards");
  assert.deepEqual(movePoint(a.points, 2, 2, 0.5)[2], [1, 0.5]);
  // Removing keeps two.
  assert.deepEqual(removePoint(a.points, 1), start);
  assert.equal(removePoint(start, 0), start, "two points stay");
  // The last of MAX_POINTS is refused.
  let many = start;
  for (let k = 1; many.length < MAX_POINTS; ++k) many = insertPoint(many, k / MAX_POINTS, 0.5).points;
  assert.equal(many.length, MAX_POINTS);
  assert.equal(insertPoint(many, 0.5 / MAX_POINTS, 0.5).index, -1);
  // Any sequence of edits keeps a list the scene takes.
  let seed = 7;
  const random = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
  let points = start;
  for (let k = 0; k < 5000; ++k) {
    const r = random(), i = Math.floor(random() * points.length);
    if (r < 0.4) points = insertPoint(points, random() * 1.2 - 0.1, random() * 1.2 - 0.1).points;
    else if (r < 0.8) points = movePoint(points, i, points[i][0] + (random() - 0.5) * 0.3, random() * 1.4 - 0.2);
    else points = removePoint(points, i);
    assert.ok(validPoints(points), `after edit ${k}: ${JSON.stringify(points)}`);
  }
});

test("opacity points: picking, the message sent, and other opacities made points", () => {
  const points = [[0, 0], [0.5, 0.5], [1, 1]];
  const px = ([x, a]) => [x * 100, (1 - a) * 50];
  assert.equal(pickPoint(points, px, 51, 26, 6), 1);
  assert.equal(pickPoint(points, px, 60, 26, 6), -1);
  // The SceneUpdate of source A's transfer function with points: the colormap kept, the scene check passes.
  const tf = { colormap: "viridis", reverse: false, opacity: opacityDocument(points) };
  assert.deepEqual(tf.opacity, { points: [[0, 0], [0.5, 0.5], [1, 1]] });
  const msg = Msg.sceneUpdate({ sources: [{ transfer_function: tf }] });
  assert.equal(JSON.stringify(msg), '{"type":"SceneUpdate","value":{"sources":[{"transfer_function":{"colormap":"viridis","reverse":false,"opacity":{"points":[[0,0],[0.5,0.5],[1,1]]}}}]}}');
  assert.equal(checkScene(msg.value), null);
  for (const bad of [[[0, 0]], [[0, 0], [0, 1]], [[0.5, 0], [0.4, 1]], [[0, 0], [1, 1.5]], [[0, 0], [1.2, 1]], [[0, 0], [1, NaN]]])
    assert.throws(() => opacityDocument(bad), JSON.stringify(bad));
  assert.throws(() => opacityDocument(Array.from({ length: MAX_POINTS + 1 }, (_, i) => [i / MAX_POINTS, 0])));
  // The default erf curve becomes a few points that follow it within 1.5 % opacity.
  const erfPoints = pointsOf(describe({ colormap: "viridis", opacity: { erf: { slope: 5, offset_x: 0.5, offset_y: 0.5 } } }));
  assert.ok(validPoints(erfPoints) && erfPoints.length <= 12 && erfPoints[0][0] === 0 && erfPoints.at(-1)[0] === 1, JSON.stringify(erfPoints));
  for (let i = 0; i <= 200; ++i) {
    const x = i / 200, want = erfOpacity({ slope: 5, offset_x: 0.5, offset_y: 0.5 }, x);
    assert.ok(Math.abs(pointsValue(erfPoints, x) - want) <= 0.0151, `at ${x}: ${pointsValue(erfPoints, x)} for ${want}`);
  }
  assert.deepEqual(pointsOf(describe({ colormap: "viridis", opacity: 0.25 })), [[0, 0.25], [1, 0.25]]);
  assert.deepEqual(simplify(() => 0.5), [[0, 0.5], [1, 0.5]]);
  // Scene points beyond [0, 1], a step, too many: clipped (the curve's values at the ends), spread, thinned.
  assert.deepEqual(editablePoints([[-1, 0], [0.5, 1], [2, 1]]), [[0, 0.6667], [0.5, 1], [1, 1]]);
  const step = editablePoints([[0, 0], [0.5, 0], [0.5, 1], [1, 1]]);
  assert.ok(validPoints(step) && step.length === 4 && step[1][0] < 0.5 && step[2][0] >= 0.5 && step[2][0] - step[1][0] <= MIN_GAP + 1e-4, JSON.stringify(step));
  const table = Array.from({ length: 4096 }, (_, i) => [i / 4095, (Math.sin(i / 100) + 1) / 2]);
  const thin = editablePoints(table);
  assert.ok(validPoints(thin) && thin.length <= MAX_POINTS, `${thin.length} points`);
  for (let i = 0; i < 4096; i += 37) assert.ok(Math.abs(pointsValue(thin, table[i][0]) - table[i][1]) < 0.01);
});

// --- the histogram --------------------------------------------------------------------------------

test("frames: a range's histogram is checked; bars on a log scale", () => {
  const entry = { source: "E_magnitude", min: 0, max: 7.3e9, unit: "V/m", mode: "percentile", unit_si: 1.7e12 };
  const counts = Array.from({ length: 64 }, (_, b) => (b * 977) % 5000);
  for (const histogram of [counts, [], Array(256).fill(0), [0, 2 ** 40]]) {
    const r = parseFrame(frame({ ...goodHeader, ranges: [{ ...entry, histogram }] }));
    assert.ok(r.ok, `${histogram.length} bins: ${r.error}`);
  }
  assert.deepEqual(parseFrame(frame({ ...goodHeader, ranges: [{ ...entry, histogram: counts }] })).value.header.ranges[0].histogram, counts);
  for (const histogram of [Array(257).fill(1), [1, -1], [1.5], ["3"], [null], [true], {}, "1,2", 7, null]) {
    const r = parseFrame(frame({ ...goodHeader, ranges: [{ ...entry, histogram }] }));
    assert.equal(r.ok, false, `accepted ${JSON.stringify(histogram)}`);
    assert.match(r.error, /histogram/);
  }
  assert.equal(parseFrame(frame(`{"step": 1, "width": 4, "height": 4, "format": "jpeg", "ranges": [{"source": "E", "min": 0, "max": 1, "histogram": [1, 1e999]}]}`)).ok, false);
  // log(1 + count) over log(1 + the largest), the fullest bin at 85 % of the curve area.
  const bars = histogramBars([0, 9, 99, 999]);
  assert.deepEqual(bars.map((b) => Number(b.toFixed(6))), [0, 0.85 / 3, (0.85 * 2) / 3, 0.85].map((b) => Number(b.toFixed(6))));
  assert.deepEqual(histogramBars(undefined), []);
  assert.deepEqual(histogramBars([0, 0]), [0, 0]);
  // The curve's canvas: x and a map to pixels and back.
  const g = curveGeometry(296, 100);
  assert.ok(Math.abs(g.x(g.px(0.3)) - 0.3) < 1e-12 && Math.abs(g.a(g.py(0.8)) - 0.8) < 1e-12 && g.py(0) < g.top && g.py(1) > 0);
});

// --- ParaView presets -------------------------------------------------------------------------------

test("ParaView presets: RGBPoints (and Points) checked, their colours and opacity shown as the renderer bakes them", () => {
  const preset = { Name: "Blue Orange", ColorSpace: "Lab", RGBPoints: [-1, 0, 0, 1, 0, 0.5, 0.5, 0.5, 3, 1, 0.5, 0], Points: [-1, 0, 0.5, 0, 3, 0.8, 0.5, 0] };
  const r = parsePreset([preset]);
  assert.ok(r.ok, r.error);
  assert.deepEqual(Object.keys(r.preset), ["RGBPoints", "Name", "Points"], "only what the renderer reads");
  const tf = { paraview: r.preset, reverse: false };
  assert.equal(checkScene({ sources: [{ transfer_function: tf }] }), null);
  const d = describe(tf);
  assert.equal(d.colour.label, "ParaView: Blue Orange");
  assert.deepEqual(d.colour.points[1], [0.25, 0.5, 0.5, 0.5], "rescaled by the first and last x");
  assert.ok(Math.abs(opacityAt(d, 0.5) - 0.4) < 1e-12, "the opacity of its Points");
  assert.equal(opacityAt(describe({ ...tf, opacity: 0.3 }), 0.9), 0.3, "an explicit opacity wins");
  for (const [bad, why] of [
    [{}, /RGBPoints/], [{ RGBPoints: [0, 0, 0, 0] }, /2 to 4096/], [{ RGBPoints: [0, 0, 0, 0, 1, 2, 0, 0] }, /\[0, 1\]/],
    [{ RGBPoints: [1, 0, 0, 0, 0, 1, 1, 1] }, /decrease/], [{ RGBPoints: [0, 0, 0, 0, 0, 1, 1, 1] }, /differ/],
    [{ RGBPoints: [0, 0, 0, 0, 1, 1, 1, "1"] }, /number/], [{ RGBPoints: [0, 0, 0, 0, 1, 1, 1, 1], Points: [0, 2, 0.5, 0, 1, 1, 0.5, 0] }, /opacity/],
    [[], /preset/], ["Viridis", /preset/],
  ]) {
    const e = parsePreset(bad);
    assert.equal(e.ok, false, `accepted ${JSON.stringify(bad)}`);
    assert.match(e.error, why);
  }
});

// --- the panels' places -------------------------------------------------------------------------------

test("panels: a moved panel stays inside the window; kept places are read back defensively", () => {
  const win = { width: 1280, height: 800 }, size = { width: 320, height: 200 };
  assert.deepEqual(clampPosition({ left: 100, top: 50 }, size, win), { left: 100, top: 50 });
  assert.deepEqual(clampPosition({ left: -40, top: -10 }, size, win), { left: 0, top: 0 });
  assert.deepEqual(clampPosition({ left: 2000, top: 900 }, size, win), { left: 960, top: 600 });
  assert.deepEqual(clampPosition({ left: 500.6, top: 10.2 }, size, win), { left: 501, top: 10 });
  assert.deepEqual(clampPosition({ left: 50, top: 50 }, { width: 320, height: 1000 }, win), { left: 50, top: 0 }, "taller than the window: its top stays in it");
  assert.deepEqual(clampPosition({ left: NaN, top: 5 }, size, win), { left: 0, top: 5 });
  assert.deepEqual(parsePlaces('{"2": {"left": 10, "top": 20}, "9": {"left": 1, "top": 1}, "3": {"left": "x", "top": 0}, "4": null}'), { 2: { left: 10, top: 20 } });
  for (const text of ["", null, "[1]", "nope", "7"]) assert.deepEqual(parsePlaces(text), {});
});
