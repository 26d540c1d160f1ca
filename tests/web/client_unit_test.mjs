#!/usr/bin/env node
// The browser client's logic without a browser (Node): what it accepts from the server, the
// messages it builds, the camera model, the erf opacity, the colormaps (which must be the
// renderer's, src/core/colormaps.cpp), the legend's ticks and model and the range control's
// messages. Exit 0 pass, 1 fail.

import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import test from "node:test";

import { parseText, parseFrame, checkScene, checkRange, Msg, describeRanges, formatValue } from "../../web/js/protocol.js";
import { orbit, pan, zoom, defaultCamera, length, sub, dot, normalize } from "../../web/js/camera.js";
import { erf, erfOpacity, describe, opacityAt } from "../../web/js/transfer.js";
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

test("erf and the erf opacity (SPEC §4)", () => {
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
