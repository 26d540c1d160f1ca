#!/usr/bin/env node
// The browser client's logic without a browser (Node): what it accepts from the server, the
// messages it builds, the camera model, the erf opacity and the colormaps (which must be the
// renderer's, src/core/colormaps.cpp). Exit 0 pass, 1 fail.

import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import test from "node:test";

import { parseText, parseFrame, checkScene, Msg, describeRanges, formatValue } from "../../web/js/protocol.js";
import { orbit, pan, zoom, defaultCamera, length, sub, dot, normalize } from "../../web/js/camera.js";
import { erf, erfOpacity, describe, opacityAt } from "../../web/js/transfer.js";
import { COLORMAP_NAMES, colormapColor } from "../../web/js/colormaps.js";
import { checkEntry } from "../../web/js/gallery.js";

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
