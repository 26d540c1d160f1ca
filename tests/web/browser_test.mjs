#!/usr/bin/env node
// The browser client in a real browser, against a real iris-server and simulation (issue 5):
// Debian's Chromium, headless, driven by playwright-core.
//
//   node tests/web/browser_test.mjs --url http://127.0.0.1:8080 --sim NAME [--token T] [--artifacts DIR]
//
// or the same through IRIS_URL, IRIS_SIM, IRIS_TOKEN, IRIS_ARTIFACTS; CHROMIUM names the browser
// (default /usr/bin/chromium), IRIS_TEST_TIMEOUT_S the whole test's limit (default 360).
// tests/web/run_browser_test.sh starts a server and a simulation and runs this.
//
// Steps: the gallery lists the simulation; connect; a frame shows (image not empty, step shown); a
// second, view-only client joins; pause (the step stops, both clients show it); orbit with the mouse
// (a different frame, the relayed camera moved); change the colour scale (a different frame, the
// second client's editor shows it too); camera presets, the scene as a document and a link, the
// background; the colour legends (one per source in the picture, their bars drawn in the
// transfer functions' colours and seen in a screenshot, their ticks within the frame's range) and the
// range control (auto, Lock, a narrow fixed range that changes the picture, invalid input not sent);
// the step stayed put; resume (the step advances); save the image (a PNG the simulation sends on
// request); fold the panels (F11). Also: the gallery's live pictures (GET /api/frame, with the token
// as a bearer, only while it is open); a panel dragged by its header (kept across a reload, inside the
// window, back with Reset layout); the box's outline and the axes against this test's own projection
// of the box (the frame's lit pixels, its silhouette, the outline's pixels, the triad's colours); the
// opacity curve's control points (added, moved, removed; the echo carries them, the picture changes)
// over the frame's histogram; a ParaView preset imported from a file.
// Screenshots of every step go to the artifacts folder. Exit 0 pass, 1 fail, 77 skipped (no browser).

import { existsSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { createRequire } from "node:module";
import { inflateSync } from "node:zlib";

const here = dirname(fileURLToPath(import.meta.url));

function options() {
  const args = process.argv.slice(2);
  const get = (flag, env, fallback) => {
    const i = args.indexOf(flag);
    if (i >= 0 && i + 1 < args.length) return args[i + 1];
    return process.env[env] ?? fallback;
  };
  if (args.includes("--help")) {
    console.log("usage: browser_test.mjs --url URL --sim NAME [--token T] [--artifacts DIR]  (or IRIS_URL, IRIS_SIM, IRIS_TOKEN, IRIS_ARTIFACTS)");
    process.exit(0);
  }
  return {
    url: get("--url", "IRIS_URL", ""),
    sim: get("--sim", "IRIS_SIM", ""),
    token: get("--token", "IRIS_TOKEN", ""),
    artifacts: resolve(get("--artifacts", "IRIS_ARTIFACTS", "web-test-artifacts")),
    chromium: process.env.CHROMIUM || "/usr/bin/chromium",
    timeoutS: Number(process.env.IRIS_TEST_TIMEOUT_S || 360),
  };
}

const opt = options();
if (!opt.url || !opt.sim) {
  console.error("browser_test: --url and --sim (or IRIS_URL and IRIS_SIM) are required");
  process.exit(2);
}
if (!existsSync(opt.chromium)) {
  console.log(`browser_test: skipped: no Chromium at ${opt.chromium}`);
  process.exit(77);
}

let chromium;
try {
  const require = createRequire(join(here, "../../web/package.json"));
  ({ chromium } = require("playwright-core"));
} catch (e) {
  console.error(`browser_test: playwright-core is not installed (run npm ci in web/): ${e.message}`);
  process.exit(1);
}

mkdirSync(opt.artifacts, { recursive: true });
const log = [];
const say = (line) => {
  const text = `[${(performance.now() / 1000).toFixed(1)} s] ${line}`;
  log.push(text);
  console.log(text);
};

// Thresholds on the 160-pixel-wide copy of the canvas: an image is "not empty" when this fraction of
// its pixels is not background; two frames "differ" when this fraction changed by more than 8 levels.
const MIN_COVERAGE = 0.003;
const MIN_CHANGED = 0.002;

class Failure extends Error {}
const check = (condition, what) => {
  if (!condition) throw new Failure(what);
  say(`ok: ${what}`);
};

/** Polls fn() (in Node) until it returns a truthy value; returns it, or throws naming `what`. The
 * timeouts here are cut-offs for what never comes, not speed bounds: a passing run never waits one
 * out (what is waited for comes within a second or two, a sanitizer or a CPU hog beside it included). */
async function until(what, fn, timeoutMs = 20000, everyMs = 100) {
  const end = Date.now() + timeoutMs;
  let last;
  for (;;) {
    try {
      last = await fn();
      if (last) return last;
    } catch (e) {
      if (e instanceof Failure) throw e;
      last = e;
    }
    if (Date.now() > end) throw new Failure(`timed out after ${timeoutMs / 1000} s waiting for ${what}${last instanceof Error ? ` (${last.message})` : ""}`);
    await new Promise((r) => setTimeout(r, everyMs));
  }
}

// The canvas' pixels, downsampled to a 160-pixel-wide grey-free RGB grid (in the page).
const grab = (page) =>
  page.evaluate(() => {
    const canvas = document.getElementById("image");
    const w = 160, h = Math.max(1, Math.round((160 * canvas.height) / canvas.width));
    const c = document.createElement("canvas");
    c.width = w;
    c.height = h;
    const ctx = c.getContext("2d");
    ctx.drawImage(canvas, 0, 0, w, h);
    return { w, h, data: Array.from(ctx.getImageData(0, 0, w, h).data) };
  });

/** Fraction of pixels whose largest channel difference exceeds 8 levels. */
function changed(a, b) {
  if (a.w !== b.w || a.h !== b.h) return 1;
  let n = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    const d = Math.max(Math.abs(a.data[i] - b.data[i]), Math.abs(a.data[i + 1] - b.data[i + 1]), Math.abs(a.data[i + 2] - b.data[i + 2]));
    if (d > 8) n += 1;
  }
  return n / (a.w * a.h);
}

/** Fraction of pixels that differ from the most common colour (the background). */
function coverage(img) {
  const counts = new Map();
  for (let i = 0; i < img.data.length; i += 4) {
    const key = (img.data[i] >> 3) * 1024 + (img.data[i + 1] >> 3) * 32 + (img.data[i + 2] >> 3);
    counts.set(key, (counts.get(key) || 0) + 1);
  }
  const most = Math.max(...counts.values());
  return 1 - most / (img.w * img.h);
}

const iris = (page, expression) => page.evaluate(`(() => { const s = window.iris; return s ? (${expression}) : null; })()`);
const shownStep = async (page) => {
  const text = (await page.textContent("#step")).trim();
  return /^\d+$/.test(text) ? Number(text) : null;
};

/** Mean of each pixel's largest channel, 0–255: a narrower range lights more of the volume. */
function brightness(img) {
  let sum = 0;
  for (let i = 0; i < img.data.length; i += 4) sum += Math.max(img.data[i], img.data[i + 1], img.data[i + 2]);
  return sum / (img.w * img.h);
}

let shot = 0;
/** Saves a numbered screenshot of the page and returns its PNG bytes. */
async function screenshot(page, name) {
  const file = join(opt.artifacts, `${String(++shot).padStart(2, "0")}-${name}.png`);
  const png = await page.screenshot({ path: file });
  say(`screenshot ${file}`);
  return png;
}

/** The pixels of a PNG as Chromium's screenshots write it (8-bit RGB or RGBA, not interlaced): rgb(x, y). */
function decodePng(png) {
  let pos = 8, w = 0, h = 0, channels = 0;
  const idat = [];
  while (pos + 8 <= png.length) {
    const length = png.readUInt32BE(pos), kind = png.toString("latin1", pos + 4, pos + 8);
    const data = png.subarray(pos + 8, pos + 8 + length);
    if (kind === "IHDR") {
      [w, h] = [data.readUInt32BE(0), data.readUInt32BE(4)];
      channels = { 2: 3, 6: 4 }[data[9]] ?? 0;
      if (data[8] !== 8 || !channels || data[12] !== 0) throw new Failure(`a screenshot PNG this test cannot read (depth ${data[8]}, type ${data[9]})`);
    } else if (kind === "IDAT") idat.push(data);
    else if (kind === "IEND") break;
    pos += 12 + length;
  }
  const raw = inflateSync(Buffer.concat(idat)), stride = w * channels, out = Buffer.alloc(h * stride);
  for (let y = 0; y < h; ++y) {
    const filter = raw[y * (stride + 1)], line = y * (stride + 1) + 1;
    for (let i = 0; i < stride; ++i) {
      const a = i >= channels ? out[y * stride + i - channels] : 0, b = y ? out[(y - 1) * stride + i] : 0;
      const c = y && i >= channels ? out[(y - 1) * stride + i - channels] : 0;
      const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
      const predicted = [0, a, b, (a + b) >> 1, pa <= pb && pa <= pc ? a : pb <= pc ? b : c][filter];
      out[y * stride + i] = (raw[line + i] + predicted) & 255;
    }
  }
  return { w, h, rgb: (x, y) => [0, 1, 2].map((k) => out[(y * w + x) * channels + k]) };
}

/**
 * What the legends show, read in the page at one moment with the frame header they were drawn from:
 * per legend (A, B) its visibility, range, ticks, lines, and pixels of its bar: the colour strip
 * (right) at the top and bottom row and the opacity part (left) at the top, with the colours the
 * scene's transfer function gives there (transfer.js, the editor's and the renderer's colours) and
 * where on the page those pixels are (for the screenshot).
 */
const legendState = (page) =>
  page.evaluate(async () => {
    const { describe, colourAt, opacityAt } = await import("/js/transfer.js");
    const s = window.iris;
    const legends = ["a", "b"].map((letter, i) => {
      const el = document.getElementById(`legend-${letter}`);
      const out = {
        visible: !!el && !el.hidden && el.offsetParent !== null,
        min: Number(el.dataset.min), max: Number(el.dataset.max), source: el.dataset.source,
        how: el.querySelector(".legend-how").textContent, constant: el.querySelector(".legend-constant").hidden ? "" : el.querySelector(".legend-constant").textContent,
        title: el.querySelector(".legend-title").textContent.replace(/\s+/g, " ").trim(),
        ticks: [...el.querySelectorAll(".legend-tick")].map((t) => ({ text: t.textContent, value: Number(t.dataset.value), y: t.getBoundingClientRect().top })),
      };
      const bar = el.querySelector(".legend-bar"), tf = s.scene.sources?.[i]?.transfer_function;
      if (!out.visible || out.constant || !tf) return out;
      const w = bar.width, h = bar.height, px = bar.getContext("2d").getImageData(0, 0, w, h).data;
      const at = (x, y) => [0, 1, 2].map((k) => px[(y * w + x) * 4 + k]);
      const d = describe(tf), rgb = (v) => colourAt(d, v).map((c) => Math.round(255 * c));
      const stripX = w - 2, rect = bar.getBoundingClientRect(), left = rect.left + bar.clientLeft, top = rect.top + bar.clientTop;
      let opaque = 0;
      for (let k = 3; k < px.length; k += 4) opaque += px[k] === 255;
      const aTop = opacityAt(d, 1 - 0.5 / h);
      out.bar = {
        w, h, opaque: opaque / (w * h),
        top: at(stripX, 0), bottom: at(stripX, h - 1), wantTop: rgb(1 - 0.5 / h), wantBottom: rgb(0.5 / h),
        // The checkerboard's first cell (#5a5a5a) under the top colour at the top opacity.
        alphaTop: at(1, 0), wantAlphaTop: rgb(1 - 0.5 / h).map((c) => Math.round(c * aTop + 90 * (1 - aTop))),
        onPage: [[stripX, 0], [stripX, h - 1], [1, 0]].map(([x, y]) => [Math.round(left + x), Math.round(top + y)]),
      };
      return out;
    });
    return { frame: s.frame, scene: s.scene, legends };
  });

/** Whether colour a is within `levels` of colour b in each of b's channels. */
const near = (a, b, levels) => b.every((v, k) => Math.abs(a[k] - v) <= levels);
const relClose = (a, b, rel = 1e-5) => Math.abs(a - b) <= rel * Math.max(Math.abs(a), Math.abs(b), 1e-30);

/**
 * Checks the legends against the frame header they were drawn from and the scene's weight and
 * transfer functions; with a screenshot's PNG, that the bars are on the page as drawn. Returns the state.
 */
function checkLegends(state, png = null) {
  const { frame, scene, legends } = state;
  const sources = scene.sources ?? [], w = scene.weight_a ?? 1;
  const shows = [sources.length === 1 || w > 0, sources.length > 1 && w < 1];
  legends.forEach((l, i) => {
    const letter = "AB"[i];
    check(l.visible === shows[i], `legend ${letter} ${shows[i] ? "shown" : "not shown"} (weight of A ${w}, ${sources.length} sources)`);
    if (!l.visible) return;
    const r = (frame.ranges ?? []).find((e) => e.source === l.source);
    check(r && l.min === r.min && l.max === r.max, `legend ${letter} (${l.title}) shows the frame's range of ${l.source}: ${l.min} … ${l.max}`);
    if (r.min === r.max) {
      check(/ = .* everywhere$/.test(l.constant) && l.ticks.length === 0, `legend ${letter}: a source that is one value everywhere says so (${l.constant}), no ticks`);
      return;
    }
    const span = r.max - r.min;
    check(l.ticks.length >= 4 && l.ticks.length <= 6, `legend ${letter}: ${l.ticks.length} ticks (${l.ticks.map((t) => t.text).join(", ")})`);
    const outside = l.ticks.filter((t) => {
      const read = Number(t.text);
      return !(Number.isFinite(read) && read >= r.min - 1e-9 * span && read <= r.max + 1e-9 * span && relClose(read, t.value, 1e-9));
    });
    check(outside.length === 0, `legend ${letter}: the tick labels are numbers within the frame's range ${r.min} … ${r.max}${outside.length ? `, not ${outside.map((t) => t.text)}` : ""}`);
    check(l.ticks.every((t, k) => k === 0 || (t.value > l.ticks[k - 1].value && t.y < l.ticks[k - 1].y)), `legend ${letter}: ticks rise up the bar`);
    const b = l.bar;
    check(b && b.opaque > 0.99, `legend ${letter}: the bar is drawn (${b ? (b.opaque * 100).toFixed(0) : 0} % of its pixels opaque)`);
    check(near(b.top, b.wantTop, 3) && near(b.bottom, b.wantBottom, 3) && !near(b.top, b.bottom, 40),
      `legend ${letter}: the bar's colours are the transfer function's: rgb(${b.top}) at the top (want ${b.wantTop}), rgb(${b.bottom}) at the bottom (want ${b.wantBottom})`);
    check(near(b.alphaTop, b.wantAlphaTop, 4), `legend ${letter}: the opacity shows over the checkerboard (rgb(${b.alphaTop}), want ${b.wantAlphaTop})`);
    if (png) {
      const seen = b.onPage.map(([x, y]) => png.rgb(x, y));
      const drawn = [b.top, b.bottom, b.alphaTop];
      check(seen.every((c, k) => near(c, drawn[k], 6)),
        `legend ${letter}: the screenshot shows the bar as drawn (${seen.map((c) => `rgb(${c})`).join(", ")})`);
    }
  });
  return state;
}

// --- the box's outline and the axes: the renderer's projection written out apart from the client's ---

const sub3 = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot3 = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross3 = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit3 = (a) => { const l = Math.hypot(...a); return a.map((v) => v / l); };

/** The camera's right, up and forward axes, as src/core/camera.h makes them. */
function cameraAxes(c) {
  const forward = unit3(sub3(c.focus, c.position)), right = unit3(cross3(forward, c.up));
  return { forward, right, up: cross3(right, forward) };
}

/** World point → continuous image coordinates [u, v] of a w × h frame: camera_ray (px + 0.5 = u) inverted. */
function rendererProjection(c, w, h) {
  const { forward, right, up } = cameraAxes(c), t = Math.tan(((c.fov_y_deg ?? 45) * Math.PI) / 360);
  return (p) => {
    const d = sub3(p, c.position), depth = dot3(d, forward);
    return [((dot3(d, right) / (depth * t * (w / h)) + 1) * w) / 2, ((1 - dot3(d, up) / (depth * t)) * h) / 2];
  };
}

const corners = (a) => Array.from({ length: 8 }, (_, i) => [i & 1 ? a[3] : a[0], i & 2 ? a[4] : a[1], i & 4 ? a[5] : a[2]]);
const boxEdges = () => [0, 1, 2, 3, 4, 5, 6, 7].flatMap((i) => [1, 2, 4].filter((b) => !(i & b)).map((b) => [i, i | b]));

/** The convex hull of 2-D points, counter-clockwise in image coordinates (monotone chain). */
function convexHull(points) {
  const p = [...points].sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  const turn = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const half = (list) => {
    const out = [];
    for (const q of list) {
      while (out.length >= 2 && turn(out[out.length - 2], out[out.length - 1], q) <= 0) out.pop();
      out.push(q);
    }
    out.pop();
    return out;
  };
  return [...half(p), ...half([...p].reverse())];
}

/**
 * What the page shows of the orientation aids, with the frame they were drawn for: the scene's camera,
 * the area, the frame's and the image canvas' sizes, the viewport's box, and (given the hull of the
 * projected box and the projected edges from this test's own projection) counts over the pixels of the
 * frame, of the outline canvas and of the triad canvas, taken in the page.
 */
const orientationState = (page, geometry = null) =>
  page.evaluate((g) => {
    const s = window.iris, image = document.getElementById("image"), outline = document.getElementById("outline");
    const state = { camera: s.scene.camera, area: s.simulation.area, frame: s.frame, imageW: image.width, imageH: image.height,
      viewW: outline.clientWidth, viewH: outline.clientHeight, outlineHidden: outline.hidden };
    if (!g) return state;
    // The frame: every pixel brighter than the background in or near the hull; the volume's edge on the hull's edges.
    const w = image.width, h = image.height, px = image.getContext("2d").getImageData(0, 0, w, h).data;
    const lit = (x, y) => {
      const xi = Math.floor(x), yi = Math.floor(y);
      if (xi < 0 || yi < 0 || xi >= w || yi >= h) return false;
      const k = (yi * w + xi) * 4;
      return Math.max(px[k], px[k + 1], px[k + 2]) > 40;
    };
    const hull = g.hull, n = hull.length;
    const normals = hull.map((a, i) => {
      const b = hull[(i + 1) % n], dx = b[0] - a[0], dy = b[1] - a[1], l = Math.hypot(dx, dy);
      return [dy / l, -dx / l];  // outward for a counter-clockwise hull in image coordinates (y down)
    });
    const outside = (x, y) => Math.max(...hull.map((a, i) => (x - a[0]) * normals[i][0] + (y - a[1]) * normals[i][1]));
    let worst = -Infinity, litCount = 0, deepInside = 0, deepLit = 0;
    for (let y = 0; y < h; ++y)
      for (let x = 0; x < w; ++x) {
        const d = outside(x + 0.5, y + 0.5), on = lit(x + 0.5, y + 0.5);
        if (on) {
          litCount += 1;
          worst = Math.max(worst, d);
        }
        if (d < -4) {
          deepInside += 1;
          deepLit += on;
        }
      }
    let edgeSamples = 0, edgeAgree = 0;
    hull.forEach((a, i) => {
      const b = hull[(i + 1) % n], [nx, ny] = normals[i];
      for (let k = 1; k < 20; ++k) {
        const t = k / 20, x = a[0] + (b[0] - a[0]) * t, y = a[1] + (b[1] - a[1]) * t;
        if (x < 4 || y < 4 || x > w - 4 || y > h - 4) continue;  // the image's own border
        edgeSamples += 1;
        edgeAgree += lit(x - 3 * nx, y - 3 * ny) && !lit(x + 3 * nx, y + 3 * ny);
      }
    });
    state.frameCheck = { worstOutside: worst, lit: litCount, fill: deepLit / Math.max(1, deepInside), edgeSamples, edgeAgree };
    // The outline canvas (device pixels): drawn along every visible edge, and nowhere far from an edge.
    if (!outline.hidden) {
      const ratio = outline.width / outline.clientWidth, ow = outline.width, oh = outline.height;
      const op = outline.getContext("2d").getImageData(0, 0, ow, oh).data;
      const alphaNear = (x, y) => {
        let best = 0;
        for (let dy = -2; dy <= 2; ++dy)
          for (let dx = -2; dx <= 2; ++dx) {
            const xi = Math.round(x * ratio) + dx, yi = Math.round(y * ratio) + dy;
            if (xi >= 0 && yi >= 0 && xi < ow && yi < oh) best = Math.max(best, op[(yi * ow + xi) * 4 + 3]);
          }
        return best;
      };
      let along = 0, alongDrawn = 0;
      for (const e of g.edges) {
        if (e.hidden) continue;
        for (let k = 1; k < 20; ++k) {
          const t = k / 20, x = e.a[0] + (e.b[0] - e.a[0]) * t, y = e.a[1] + (e.b[1] - e.a[1]) * t;
          if (x < 0 || y < 0 || x >= ow / ratio || y >= oh / ratio) continue;
          along += 1;
          alongDrawn += alphaNear(x, y) > 100;
        }
      }
      const distance = (x, y) => Math.min(...g.edges.map((e) => {
        const dx = e.b[0] - e.a[0], dy = e.b[1] - e.a[1], t = Math.max(0, Math.min(1, ((x - e.a[0]) * dx + (y - e.a[1]) * dy) / (dx * dx + dy * dy)));
        return Math.hypot(x - e.a[0] - t * dx, y - e.a[1] - t * dy);
      }));
      let drawn = 0, stray = 0;
      for (let y = 0; y < oh; y += 1)
        for (let x = 0; x < ow; x += 1)
          if (op[(y * ow + x) * 4 + 3] > 40) {
            drawn += 1;
            stray += distance((x + 0.5) / ratio, (y + 0.5) / ratio) > 3.5;
          }
      state.outlineCheck = { along, alongDrawn, drawn, stray };
    }
    // The triad: at a point along each axis the test expects, that axis' colour leads.
    const triad = document.getElementById("triad"), tr = triad.width / triad.clientWidth;
    const tp = triad.getContext("2d").getImageData(0, 0, triad.width, triad.height).data;
    state.triad = g.axes.map((a) => {
      const x = Math.round((triad.clientWidth / 2 + a.dx * 14) * tr), y = Math.round((triad.clientHeight / 2 + a.dy * 14) * tr);
      const k = (y * triad.width + x) * 4;
      return { ...a, rgb: [tp[k], tp[k + 1], tp[k + 2]], alpha: tp[k + 3] };
    });
    return state;
  }, geometry);

/**
 * Checks the outline and the triad of the frame on screen against this test's own projection of the
 * area with the scene's camera. The volume must fill the box (a constant opacity everywhere).
 */
async function checkOrientation(page, what) {
  const st = await orientationState(page);
  const c = { fov_y_deg: 45, ...st.camera }, fw = st.frame.width, fh = st.frame.height;
  const project = rendererProjection(c, fw, fh);
  const pts = corners(st.area).map(project);
  const hull = convexHull(pts);
  // The image canvas' pixels (the frame scaled by its header's scale) and the viewport's CSS pixels.
  const sx = st.imageW / fw, sy = st.imageH / fh;
  const scale = Math.min(st.viewW / st.imageW, st.viewH / st.imageH);
  const ox = (st.viewW - st.imageW * scale) / 2, oy = (st.viewH - st.imageH * scale) / 2;
  const toView = ([u, v]) => [ox + u * sx * scale, oy + v * sy * scale];
  // Hidden edges: both faces they bound face away from the camera.
  const faceSeen = (axis, side) => (c.position[axis] - st.area[axis + 3 * side]) * (side ? 1 : -1) > 0;
  const edges = boxEdges().map(([i, j]) => {
    const along = [1, 2, 4].indexOf(i ^ j), others = [0, 1, 2].filter((a) => a !== along);
    return { a: toView(pts[i]), b: toView(pts[j]), hidden: others.every((axis) => !faceSeen(axis, (i >> axis) & 1)) };
  });
  const { right, up } = cameraAxes(c);
  const axes = [0, 1, 2].map((axis) => {
    const e = [0, 0, 0];
    e[axis] = 1;
    return { axis, dx: dot3(e, right), dy: -dot3(e, up) };
  }).filter((a) => Math.hypot(a.dx, a.dy) > 0.35);
  const got = await orientationState(page, { hull: hull.map(([u, v]) => [u * sx, v * sy]), edges, axes });
  const f = got.frameCheck;
  check(f.lit > 0.05 * st.imageW * st.imageH && f.fill > 0.97, `${what}: the volume fills the box (${(f.fill * 100).toFixed(1)} % of the hull's inside lit)`);
  check(f.worstOutside <= 3, `${what}: the projected corners enclose every lit pixel of the frame (the farthest ${f.worstOutside.toFixed(2)} px outside the hull)`);
  check(f.edgeSamples >= 40 && f.edgeAgree >= 0.9 * f.edgeSamples,
    `${what}: the volume's silhouette is the hull's edges within 3 px (${f.edgeAgree} of ${f.edgeSamples} points lit inside and dark outside)`);
  const o = got.outlineCheck;
  check(o && o.along >= 40 && o.alongDrawn >= 0.95 * o.along, `${what}: the outline is drawn along every visible edge (${o?.alongDrawn} of ${o?.along} points)`);
  check(o.stray === 0 && o.drawn > 0, `${what}: and nowhere else (${o.drawn} pixels drawn, ${o.stray} farther than 3.5 px from an edge)`);
  const rgbName = ["red", "green", "blue"];
  const wrong = got.triad.filter((a) => a.alpha < 200 || a.rgb.indexOf(Math.max(...a.rgb)) !== a.axis);
  check(got.triad.length >= 2 && wrong.length === 0, `${what}: the triad's axes point where the camera sees them: ${got.triad.map((a) =>
    `${"xyz"[a.axis]} (${a.dx.toFixed(2)}, ${a.dy.toFixed(2)}) rgb(${a.rgb})`).join(", ")}${wrong.length ? ` — not ${wrong.map((a) => rgbName[a.axis]).join(", ")}` : ""}`);
  return { hull, edges, toView };
}

function watch(page, label, problems) {
  page.on("pageerror", (e) => problems.push(`${label}: uncaught ${e.message}`));
  page.on("console", (m) => {
    const text = m.text();
    if (m.type() === "error" || m.type() === "warning") log.push(`${label} console.${m.type()}: ${text}`);
    if (/^iris: ignoring a malformed/.test(text)) problems.push(`${label}: ${text}`);
  });
}

async function run() {
  const browser = await chromium.launch({
    executablePath: opt.chromium,
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
  });
  const problems = [];
  try {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
    const page = await context.newPage();
    watch(page, "steering client", problems);
    const base = opt.url.replace(/\/$/, "");
    // The gallery's picture requests (GET /api/frame), with the credentials they showed.
    const frameRequests = [];
    page.on("request", (r) => {
      const u = new URL(r.url());
      if (u.pathname === "/api/frame") frameRequests.push({ url: r.url(), sim: u.searchParams.get("sim"), auth: r.headers().authorization ?? "", at: Date.now() });
    });

    // 1. The gallery lists the simulation.
    await page.goto(`${base}/${opt.token ? `?token=${encodeURIComponent(opt.token)}` : ""}`);
    const card = page.locator(`.gallery-card[data-name="${opt.sim}"]`);
    await card.waitFor({ state: "visible", timeout: 60000 });
    check(await page.isVisible("#gallery"), `the gallery lists ${opt.sim}`);
    await screenshot(page, "gallery");

    // 2. Connect (keyboard: the card has the focus, Enter connects) and see a frame.
    await card.focus();
    await page.keyboard.press("Enter");
    await until("the first frame", async () => (await iris(page, "s.framesShown")) > 0, 60000);
    check(await page.isHidden("#gallery"), "the gallery closes on connecting");
    const step0 = await until("a step in the read-out", () => shownStep(page));
    check(step0 !== null, `the step is shown (${step0})`);
    // The fields start at zero (a laser enters the box): wait for something to see.
    const first = await until("a frame that is not empty", async () => {
      const img = await grab(page);
      return coverage(img) > MIN_COVERAGE ? img : null;
    }, 120000, 500);
    const firstStep = await shownStep(page);
    check(true, `the image is not empty (${(coverage(first) * 100).toFixed(1)} % of pixels not background, step ${firstStep})`);
    // The demo's first view: the pulse in E and the wake in |ρ|, each source's range in the read-out.
    await until("the ranges read-out", async () => /E_magnitude .*V\/m/.test(await page.textContent("#ranges")) &&
      /charge_density/.test(await page.textContent("#ranges")));
    check(true, `the ranges read-out says: ${await page.textContent("#ranges")}`);
    const notice = await page.textContent("#constant-notice");
    if (await page.isVisible("#constant-notice")) check(/everywhere at step \d+/.test(notice), `a constant source is said in words: ${notice}`);
    await screenshot(page, "demo-first");
    // Running, the pulse moves: a later frame differs, and is still not empty.
    const later = await until("a frame of a later step that differs", async () => {
      await page.waitForTimeout(500);
      const s = await shownStep(page);
      if (s === null || s < firstStep + 16) return null;
      const img = await grab(page);
      return changed(first, img) > MIN_CHANGED && coverage(img) > MIN_COVERAGE ? img : null;
    }, 120000, 100);
    check(true, `the pulse moves: step ${firstStep} → ${await shownStep(page)} changed ${(changed(first, later) * 100).toFixed(1)} % of the pixels, ${(coverage(later) * 100).toFixed(1)} % not background`);
    await screenshot(page, "demo-later");
    const frame0 = await iris(page, "s.frame");
    check(frame0.width > 0 && frame0.height > 0, `the frame header is ${frame0.width}×${frame0.height} ${frame0.format}`);
    check((await page.textContent("#conn-state")).includes("connected"), "the status says connected");
    check(opt.token ? await iris(page, "s.canSteer") : true, "the client may steer with the token");
    await screenshot(page, "first-frame");

    // 2b. The gallery's live pictures (G): each card shows its simulation's latest frame (GET
    // /api/frame), fetched with the token as a bearer and never with it in an address, refreshed every
    // 2–3 s while the gallery is open and not at all while it is closed.
    const closedFrom = frameRequests.length;
    await page.waitForTimeout(3000);  // a window in which nothing may be fetched (not a bound)
    check(frameRequests.length === closedFrom, `no picture is fetched while the gallery is closed (${frameRequests.length - closedFrom} requests in 3 s)`);
    const stepAtOpen = await iris(page, "s.frame.step");
    await page.locator("#viewport").focus();
    await page.keyboard.press("g");
    await until("the gallery (G)", () => page.isVisible("#gallery"));
    const cardPicture = () => page.evaluate((name) => {
      const card = document.querySelector(`.gallery-card[data-name="${name}"]`), img = card?.querySelector(".card-thumb");
      if (!img || img.hidden || !img.complete || !(img.naturalWidth > 0)) return null;
      const text = [...card.querySelectorAll(".card-name, .card-meta")].map((el) => el.textContent).join(" ").replace(/\s+/g, " ").trim();
      return { w: img.naturalWidth, h: img.naturalHeight, src: img.src, step: Number(img.dataset.step), text };
    }, opt.sim);
    // (the card may still show the picture of the gallery's first opening: wait for this one's)
    const pic = await until("the card's picture of the step shown or later", async () => {
      const p = await cardPicture();
      return p && p.step >= stepAtOpen && / step \d+/.test(p.text) ? p : null;
    }, 20000);
    check(Math.abs(pic.w / pic.h - frame0.width / frame0.height) < 0.02 && Number.isInteger(pic.step),
      `the card shows the latest picture: ${pic.w}×${pic.h} (the frames' ${frame0.width}×${frame0.height}), step ${pic.step}`);
    check(pic.src.startsWith("blob:") && !pic.src.includes("token"), `the picture is an object URL (${pic.src.slice(0, 24)}…)`);
    check(pic.text.includes(opt.sim) && pic.text.includes(`${frame0.width * (frame0.scale ?? 1)}×${frame0.height * (frame0.scale ?? 1)}`) && /running step \d+/.test(pic.text),
      `the card says its name, size, state and step: ${pic.text.slice(0, 80)}…`);
    const mine = frameRequests.slice(closedFrom).filter((r) => r.sim === opt.sim);
    check(mine.length > 0 && mine.every((r) => r.auth === `Bearer ${opt.token}` && !/token/.test(r.url)),
      `the pictures are fetched with the token as a bearer, not in the address (${mine.length} requests: ${mine[0].url.replace(base, "")})`);
    const laterPic = await until("a later picture", async () => {
      const p = await cardPicture();
      return p && p.step > pic.step ? p : null;
    }, 30000);
    check(laterPic.src !== pic.src, `the picture refreshes while the gallery is open: step ${pic.step} → ${laterPic.step}`);
    const openFrom = frameRequests.length;
    await page.waitForTimeout(6000);  // six seconds of the open gallery (not a bound)
    const perSix = frameRequests.slice(openFrom).filter((r) => r.sim === opt.sim).length;
    check(perSix >= 2 && perSix <= 4, `one picture every 2–3 s: ${perSix} requests in 6 s`);
    check(await page.evaluate((url) => fetch(url).then(() => "still there", () => "revoked"), pic.src) === "revoked", "the previous picture's object URL is given back");
    await screenshot(page, "gallery-pictures");
    // A simulation without a picture (404): its card keeps its text and says so.
    const noFrame = (url) => url.pathname === "/api/frame";
    await page.route(noFrame, (route) => route.fulfill({ status: 404, contentType: "text/plain", body: "no picture yet" }));
    const without = await until("the card without a picture", () => page.evaluate((name) => {
      const card = document.querySelector(`.gallery-card[data-name="${name}"]`);
      const img = card.querySelector(".card-thumb"), note = card.querySelector(".card-nopic");
      return img.hidden && !note.hidden && !img.getAttribute("src") ? { note: note.textContent, text: card.querySelector(".card-name").textContent } : null;
    }, opt.sim), 15000);
    check(without.note === "no picture yet" && without.text === opt.sim, `a card whose picture fails says "${without.note}" and keeps its text (${without.text})`);
    await page.unroute(noFrame);
    await page.keyboard.press("Escape");
    await until("the gallery closed", () => page.isHidden("#gallery"));
    const shutFrom = frameRequests.length;
    await page.waitForTimeout(3000);  // a window in which nothing may be fetched (not a bound)
    check(frameRequests.length === shutFrom, `closed again, the gallery fetches nothing (${frameRequests.length - shutFrom} requests in 3 s)`);

    // 2c. A panel dragged by its header: it floats where it was put, the others close up, it stays
    // there across a reload, never leaves the window, still folds with its key, and Reset layout puts
    // it back.
    const clipPanel = page.locator('.panel[data-panel="5"]'), tfPanel = page.locator('.panel[data-panel="2"]');
    const home = await clipPanel.boundingBox(), tfHome = await tfPanel.boundingBox();
    const grip = await clipPanel.locator("header h2").boundingBox();
    const drag = async (from, to) => {
      await page.mouse.move(...from);
      await page.mouse.down();
      await page.mouse.move(...to, { steps: 12 });
      await page.mouse.up();
    };
    const gripAt = [grip.x + grip.width / 2, grip.y + grip.height / 2];
    const target = { x: 420, y: 300 };
    await drag(gripAt, [gripAt[0] + target.x - home.x, gripAt[1] + target.y - home.y]);
    const placed = await clipPanel.boundingBox();
    check(Math.abs(placed.x - target.x) <= 1 && Math.abs(placed.y - target.y) <= 1 && Math.abs(placed.width - home.width) <= 1,
      `the Clipping panel dragged by its header from (${home.x}, ${home.y}) to (${placed.x}, ${placed.y})`);
    check((await tfPanel.boundingBox()).y < tfHome.y - 20, "the panels below it in its column close up");
    const stored = await page.evaluate(() => JSON.parse(localStorage.getItem("iris.panels.places") || "{}"));
    check(stored[5] && stored[5].left === Math.round(placed.x) && stored[5].top === Math.round(placed.y), `its place is kept (${JSON.stringify(stored)})`);
    await screenshot(page, "panel-moved");
    await page.reload();
    await until("a frame after the reload", async () => (await iris(page, "s.framesShown")) > 0, 60000);
    const reloaded = await clipPanel.boundingBox();
    check(Math.abs(reloaded.x - placed.x) <= 1 && Math.abs(reloaded.y - placed.y) <= 1, `after a reload it is where it was put (${reloaded.x}, ${reloaded.y})`);
    const grip2 = await clipPanel.locator("header h2").boundingBox();
    await drag([grip2.x + 10, grip2.y + grip2.height / 2], [1275, 795]);
    const edge = await clipPanel.boundingBox(), win = await page.evaluate(() => [innerWidth, innerHeight]);
    check(edge.x + edge.width <= win[0] && edge.y + edge.height <= win[1] && edge.x >= win[0] - edge.width - 1 && edge.y >= win[1] - edge.height - 1,
      `dragged past the corner, it stops at the window's edge (${edge.x}, ${edge.y}, ${edge.width}×${edge.height} in ${win[0]}×${win[1]})`);
    await page.locator("#viewport").focus();
    await page.keyboard.press("F5");
    check(await clipPanel.evaluate((el) => el.classList.contains("folded")), "a moved panel still folds with its key (F5)");
    const folded = await clipPanel.boundingBox();
    check(folded.y + folded.height <= win[1] && folded.height < edge.height, `folded, it stays in the window (${folded.y} + ${folded.height})`);
    await page.keyboard.press("F5");
    await page.click("#reset-layout");
    const back = await clipPanel.boundingBox();
    check(Math.abs(back.x - home.x) <= 1 && Math.abs(back.y - home.y) <= 1 && !(await clipPanel.evaluate((el) => el.classList.contains("moved"))),
      `Reset layout puts it back (${back.x}, ${back.y})`);
    check(await page.evaluate(() => localStorage.getItem("iris.panels.places")) === "{}" && await page.isDisabled("#reset-layout"), "and forgets the place");

    // 3. A second client, without the token: it watches the same simulation.
    const viewer = await context.newPage();
    watch(viewer, "viewing client", problems);
    await viewer.goto(`${base}/?sim=${encodeURIComponent(opt.sim)}`);
    await until("a frame in the second client", async () => (await iris(viewer, "s.framesShown")) > 0, 60000);
    check(await viewer.isVisible("#view-only"), "the second client is view-only without the token");
    check(await viewer.isDisabled("#pause"), "its steering controls are disabled");
    check(await viewer.isDisabled("#quality") && await viewer.isDisabled("#adaptive"),
      "the stream's quality controls too (the server refuses them from a watcher)");
    check(await viewer.isDisabled("#range-a select") && await viewer.isDisabled("#range-a .range-lock") && await viewer.isDisabled("#range-a .range-lo"),
      "and the range controls");
    check(await viewer.isEnabled("#legend-toggle") && await viewer.isVisible("#legend-a"), "a watcher has the legend too (it steers nothing)");
    check(await viewer.isEnabled("#outline-toggle") && await viewer.isVisible("#outline") && await viewer.isVisible("#triad"), "and the box's outline and the axes");
    check(await viewer.isDisabled("#tf-a .tf-import") && !(await viewer.evaluate(() => document.querySelector("#tf-a canvas.tf-curve").classList.contains("editable"))),
      "its opacity curve and preset import are not editable");
    // A watcher's gallery shows the pictures too, asked for without any token.
    const watcherRequests = [];
    viewer.on("request", (r) => { if (new URL(r.url()).pathname === "/api/frame") watcherRequests.push(r.headers().authorization ?? ""); });
    await viewer.locator("#viewport").focus();
    await viewer.keyboard.press("g");
    await until("the watcher's gallery picture", () => viewer.evaluate((name) => {
      const img = document.querySelector(`.gallery-card[data-name="${name}"] .card-thumb`);
      return img && !img.hidden && img.naturalWidth > 0;
    }, opt.sim), 20000);
    check(watcherRequests.length > 0 && watcherRequests.every((a) => a === ""), `a watcher's gallery shows the picture too, asked for without a token (${watcherRequests.length} requests)`);
    await viewer.keyboard.press("Escape");

    // 3b. A wrong token is refused, and the page says so where the picture would be (its console's
    // failed WebSocket is the expected refusal, so this page is not watched for errors).
    if (opt.token) {
      const wrong = await context.newPage();
      await wrong.goto(`${base}/?sim=${encodeURIComponent(opt.sim)}&token=not-the-token`);
      const said = await until("the refusal where the picture would be", async () => {
        const text = await wrong.textContent("#placeholder");
        return (await wrong.isVisible("#placeholder")) && /^Not connected to .*refused the steering token/.test(text) ? text : null;
      }, 30000);
      check(true, `a wrong token is said on the page: ${said}`);
      await screenshot(wrong, "wrong-token");
      await wrong.close();
    }

    // 4. Pause: the state comes back from the simulation through the server, to both clients.
    await page.click("#pause");
    await until("SimState paused", () => iris(page, "s.simState.paused === true"), 20000);
    await until("the Play button", async () => (await page.textContent("#pause")).trim() === "Play");
    await until("the second client to see the pause", () => iris(viewer, "s.simState.paused === true"), 20000);
    check(true, "pause reached the simulation and both clients show it");
    // The step it paused at, as the simulation says; then a frame of that step (frames of the steps
    // before may still be on their way, however long a loaded machine takes: waited for, not slept).
    const pausedStep = await iris(page, "s.simState.step");
    check(typeof pausedStep === "number", `SimState carries the paused step (${pausedStep})`);
    await until(`a frame of the paused step ${pausedStep}`, async () => (await iris(page, "s.frame && s.frame.step")) === pausedStep);
    await screenshot(page, "paused");

    // 5. Orbit with the left mouse button: a different frame, and the relayed camera moved.
    const before = await grab(page);
    const camera0 = await iris(page, "s.scene.camera ? s.scene.camera.position : s.camera.position");
    const box = await page.locator("#viewport").boundingBox();
    const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
    await page.mouse.move(cx, cy);
    await page.mouse.down({ button: "left" });
    await page.mouse.move(cx + 160, cy + 40, { steps: 16 });
    await page.mouse.up({ button: "left" });
    const moved = await until("the relayed SceneState camera to move", async () => {
      const p = await iris(page, "s.scene.camera && s.scene.camera.position");
      return p && Math.hypot(p[0] - camera0[0], p[1] - camera0[1], p[2] - camera0[2]) > 1e-6 * (1 + Math.hypot(...camera0)) ? p : null;
    });
    say(`camera ${JSON.stringify(camera0)} → ${JSON.stringify(moved)}`);
    const afterOrbit = await until("a different frame after orbiting", async () => {
      await page.waitForTimeout(300);
      const img = await grab(page);
      return changed(before, img) > MIN_CHANGED ? img : null;
    });
    check(true, `orbiting changed ${(changed(before, afterOrbit) * 100).toFixed(1)} % of the pixels`);
    await screenshot(page, "orbited");

    // 6. Another colour scale for source A: applied in the image and shown by the other client.
    const current = await page.inputValue("#tf-a select");
    const next = current === "viridis" ? "grayscale" : "viridis";
    await page.selectOption("#tf-a select", next);
    await until(`the relayed SceneState to carry colormap ${next}`, () =>
      iris(page, `s.scene.sources && s.scene.sources[0].transfer_function && s.scene.sources[0].transfer_function.colormap === ${JSON.stringify(next)}`));
    const afterMap = await until("a different frame after changing the colour scale", async () => {
      await page.waitForTimeout(300);
      const img = await grab(page);
      return changed(afterOrbit, img) > MIN_CHANGED ? img : null;
    });
    check(true, `colour scale ${current} → ${next} changed ${(changed(afterOrbit, afterMap) * 100).toFixed(1)} % of the pixels`);
    await until("the second client's editor to show the new colour scale", async () => (await viewer.inputValue("#tf-a select")) === next);
    check(true, "the second client shows the same transfer function");
    await screenshot(page, "colormap");
    await screenshot(viewer, "viewer-colormap");

    // 6a. Camera presets: the view from +z, straight down the z axis, y up; the physical time and
    // the box's size beside the step.
    const beforePreset = await grab(page);
    await page.click('button.preset[data-view="+z"]');
    const along = await until("the relayed camera looking down z", async () => {
      const c = await iris(page, "s.scene.camera");
      if (!c) return null;
      const d = [0, 1, 2].map((a) => c.position[a] - c.focus[a]), n = Math.hypot(...d);
      return d[2] / n > 0.999 && c.up[1] > 0.999 ? d.map((v) => v / n) : null;
    });
    const fromZ = await until("a different frame from +z", async () => {
      await page.waitForTimeout(300);
      const img = await grab(page);
      return changed(beforePreset, img) > MIN_CHANGED && coverage(img) > MIN_COVERAGE ? img : null;
    });
    check(true, `the +z preset: view direction ${along.map((v) => v.toFixed(3)).join(", ")}, ${(changed(beforePreset, fromZ) * 100).toFixed(1)} % of the pixels changed`);
    const time = await page.textContent("#sim-time"), boxSize = await page.textContent("#box-size");
    check(/^t = [\d.]+ [fpnµm]?s$/.test(time), `the physical time beside the step: ${time}`);
    check(/^· box [\d.]+ × [\d.]+ × [\d.]+ [fpnµm]?m$/.test(boxSize), `the box's size: ${boxSize}`);
    await screenshot(page, "view-from-z");

    // 6a'. The view as a document and as a link. Download the scene document; load an edited copy
    // (mode mip) and see the simulation take it; the page's address then carries that view, and a
    // fresh page opened with it (and the token) sends it back after the view changed meanwhile.
    const [sceneDownload] = await Promise.all([page.waitForEvent("download", { timeout: 20000 }), page.click("#download-scene")]);
    const sceneFile = join(opt.artifacts, "scene.json");
    await sceneDownload.saveAs(sceneFile);
    const doc = JSON.parse(readFileSync(sceneFile, "utf8"));
    check(sceneDownload.suggestedFilename().endsWith(".scene.json") && doc.camera && Array.isArray(doc.sources) && doc.mode === "alpha",
      `Download scene writes the scene document (${sceneDownload.suggestedFilename()}: camera, ${doc.sources.length} sources, mode ${doc.mode})`);
    const mipFile = join(opt.artifacts, "scene-mip.json");
    writeFileSync(mipFile, JSON.stringify({ ...doc, mode: "mip" }));
    const beforeLoad = await grab(page);
    await page.setInputFiles("#load-scene-file", mipFile);
    await until("the loaded scene (mode mip) relayed", () => iris(page, "s.scene.mode === 'mip'"));
    await until("a different frame in mip", async () => {
      await page.waitForTimeout(300);
      return changed(beforeLoad, await grab(page)) > MIN_CHANGED;
    });
    check(await page.isChecked('input[name="mode"][value="mip"]'), "Load scene sends it: the simulation renders mip and the panel shows it");
    const hash = await until("the view in the address", async () => {
      const h = await page.evaluate(() => location.hash);
      return /^#scene=[A-Za-z0-9_-]+$/.test(h) ? h : null;
    });
    await page.check('input[name="mode"][value="alpha"]');
    await until("mode alpha again", () => iris(page, "s.scene.mode === 'alpha'"));
    const linkPage = await context.newPage();
    watch(linkPage, "link client", problems);
    await linkPage.goto(`${base}/?sim=${encodeURIComponent(opt.sim)}&token=${encodeURIComponent(opt.token)}${hash}`);
    await until("the link's view (mip) applied to the simulation", () => iris(page, "s.scene.mode === 'mip'"), 30000);
    check(true, `a link to the view (${hash.length} characters) opens it: the simulation is back in mip`);
    await linkPage.close();
    await page.check('input[name="mode"][value="alpha"]');
    await until("mode alpha again", () => iris(page, "s.scene.mode === 'alpha'"));

    // 6b. Another background: the image and the space around it (the viewport) both take it.
    await page.locator("#background").fill("#203048");
    await until("the relayed SceneState background", () => iris(page, "s.scene.background && Math.abs(s.scene.background[2] - 72 / 255) < 0.01"));
    const around = await until("the viewport around the image in the new background", async () => {
      const bg = await page.evaluate(() => getComputedStyle(document.getElementById("viewport")).backgroundColor);
      return bg === "rgb(32, 48, 72)" ? bg : null;
    });
    const corner = await until("the image's corner in the new background", async () => {
      await page.waitForTimeout(300);
      const img = await grab(page);
      const [r, g, b] = img.data.slice(0, 3);
      return Math.abs(r - 32) < 12 && Math.abs(g - 48) < 12 && Math.abs(b - 72) < 12 ? [r, g, b] : null;
    });
    check(true, `background #203048: around the image ${around}, the image's corner rgb(${corner.join(", ")})`);
    await screenshot(page, "background");
    await page.locator("#background").fill("#000000");
    await until("the background back to black", () => iris(page, "s.scene.background && s.scene.background.every((c) => c === 0)"));

    // 6c. The colour legends over the image: one per source in the picture (the demo's A and B at
    // weight 0.5), drawn from the range the frame shown was rendered with, in the colours of the
    // scene's transfer functions, and on the page as drawn (the screenshot's pixels).
    await until("a frame in the black background", async () => {
      await page.waitForTimeout(300);
      const [r, g, b] = (await grab(page)).data.slice(0, 3);
      return r + g + b < 24;
    });
    const legendPng = decodePng(await screenshot(page, "legend"));
    const shown = checkLegends(await legendState(page), legendPng);
    say(`legends: ${shown.legends.filter((l) => l.visible).map((l) => `${l.title}: ${l.constant || l.ticks.map((t) => t.text).join(" ")} (${l.how})`).join("; ")}`);
    const rangeA = () => iris(page, "s.scene.sources[0].range");
    const entryA = () => iris(page, "s.frame.ranges && s.frame.ranges[0]");
    check(JSON.stringify(await rangeA()) === JSON.stringify({ percentile: [0.01, 99.99] }) && (await page.inputValue("#range-a select")) === "percentile" &&
      (await page.inputValue("#range-a .range-lo")) === "0.01" && (await page.inputValue("#range-a .range-hi")) === "99.99",
      "source A's range is the default percentile 0.01–99.99 %, and the control shows it");
    check(["percentile", "auto"].includes((await entryA()).mode), `the frame says how: ${(await entryA()).mode}`);

    // The range control: auto (the global min and max) ...
    await page.selectOption("#range-a select", "auto");
    await until("the relayed range auto", async () => (await rangeA()) === "auto");
    const auto = await until("a frame rendered with the automatic range", async () => {
      const e = await entryA();
      return e && e.mode === "auto" ? e : null;
    });
    check(auto.min < auto.max && auto.unit === "V/m" && auto.unit_si > 0, `auto: E_magnitude ${auto.min} … ${auto.max} ${auto.unit} (unit_si ${auto.unit_si})`);
    await page.waitForTimeout(500);  // the frame of the auto range is the one on screen
    const imgAuto = await grab(page);
    check((await legendState(page)).legends[0].how === "auto (min–max)", "the legend says auto (min–max)");
    // ... Lock: the range of the frame shown, fixed (in the simulation's units: the frame's over unit_si) ...
    await page.click("#range-a .range-lock");
    const lockedRange = await until("the relayed fixed range", async () => {
      const r = await rangeA();
      return Array.isArray(r) ? r : null;
    });
    // The scene keeps single precision and its echo writes each number's shortest decimal: compare as floats.
    const sameFloats = (a, b) => a.length === b.length && a.every((v, k) => Math.fround(v) === Math.fround(b[k]));
    check(sameFloats(lockedRange, [auto.min / auto.unit_si, auto.max / auto.unit_si]),
      `Lock sends the frame's range: [${lockedRange}] = [${auto.min}, ${auto.max}] / ${auto.unit_si}`);
    const locked = await until("a frame rendered with the locked range", async () => {
      const e = await entryA();
      return e && e.mode === "fixed" ? e : null;
    });
    check(relClose(locked.min, auto.min) && relClose(locked.max, auto.max), `the locked frame's range is the one locked: ${locked.min} … ${locked.max} ${locked.unit}`);
    await until("the legend to say locked", async () => (await legendState(page)).legends[0].how === "locked");
    check((await page.inputValue("#range-a select")) === "fixed" && relClose(Number(await page.inputValue("#range-a .range-max")), auto.max, 1e-6) &&
      (await page.textContent("#range-a .range-fixed-unit")) === "V/m", `the control shows fixed ${await page.inputValue("#range-a .range-min")} … ${await page.inputValue("#range-a .range-max")} V/m`);
    // ... and a narrow fixed range, typed in V/m: more of the field reaches the top of the colour scale.
    // (typed as a person would: three digits, "5.16e11")
    const narrowText = (auto.min + 0.1 * (auto.max - auto.min)).toExponential(2).replace("e+", "e"), narrowMax = Number(narrowText);
    check(narrowMax > auto.min, `a tenth of the range: max ${narrowText} V/m`);
    await page.fill("#range-a .range-max", narrowText);
    await page.press("#range-a .range-max", "Enter");
    const narrowRaw = [Number(await page.inputValue("#range-a .range-min")) / auto.unit_si, narrowMax / auto.unit_si];
    await until("the relayed narrow range", async () => {
      const r = await rangeA();
      return Array.isArray(r) && sameFloats(r, narrowRaw);
    });
    const narrow = await until("a frame rendered with the narrow range", async () => {
      const e = await entryA();
      return e && e.mode === "fixed" && relClose(e.max, narrowMax) ? e : null;
    });
    const imgFixed = await until("the picture of the narrow range", async () => {
      await page.waitForTimeout(300);
      const img = await grab(page);
      return changed(imgAuto, img) > MIN_CHANGED ? img : null;
    });
    const [bAuto, bFixed] = [brightness(imgAuto), brightness(imgFixed)];
    say(`auto → fixed [${narrow.min}, ${narrow.max}]: brightness ${bAuto.toFixed(2)} → ${bFixed.toFixed(2)}, coverage ${(coverage(imgAuto) * 100).toFixed(1)} % → ${(coverage(imgFixed) * 100).toFixed(1)} %`);
    check(bFixed > bAuto * 1.1, `a range of a tenth lights up more of the picture (brightness ${bAuto.toFixed(2)} → ${bFixed.toFixed(2)}, ${(changed(imgAuto, imgFixed) * 100).toFixed(1)} % of the pixels changed)`);
    const narrowLegend = checkLegends(await legendState(page), decodePng(await screenshot(page, "range-fixed")));
    check(narrowLegend.legends[0].how === "fixed" && narrowLegend.legends[0].max === narrow.max, `the legend follows: ${narrowLegend.legends[0].ticks.map((t) => t.text).join(" ")} (fixed)`);
    // Back to the default percentiles; then a low percentile above the high one is not sent, and says so.
    await page.selectOption("#range-a select", "percentile");
    await until("the relayed percentile range", async () => JSON.stringify(await rangeA()) === JSON.stringify({ percentile: [0.01, 99.99] }));
    await until("a frame of the percentile range", async () => ["percentile", "auto"].includes((await entryA())?.mode) && (await entryA()).max !== narrow.max);
    const sentBefore = await iris(page, "s.stats.sent");
    await page.fill("#range-a .range-hi", "0.005");
    await page.press("#range-a .range-hi", "Enter");
    await page.waitForTimeout(800);  // a window in which nothing may be sent (not a bound)
    const invalid = await page.evaluate(() => {
      const hi = document.querySelector("#range-a .range-hi"), note = document.querySelector("#range-a .range-error");
      return { invalid: hi.matches(":invalid"), title: hi.title, note: note.hidden ? "" : note.textContent };
    });
    check(invalid.invalid && invalid.title && invalid.note === invalid.title, `hi 0.005 % below lo 0.01 %: the field is marked invalid ("${invalid.note}")`);
    check((await iris(page, "s.stats.sent")) === sentBefore && JSON.stringify(await rangeA()) === JSON.stringify({ percentile: [0.01, 99.99] }),
      "and nothing was sent: the simulation keeps 0.01–99.99 %");
    await screenshot(page, "range-invalid");
    await page.fill("#range-a .range-hi", "99.99");
    await page.press("#range-a .range-hi", "Enter");
    await until("the field valid again", () => page.evaluate(() => !document.querySelector("#range-a .range-hi").matches(":invalid")));
    // The legend is this browser's choice: off and on again.
    await page.uncheck("#legend-toggle");
    check(await page.isHidden("#legends"), "the Legend box hides the legends");
    await page.check("#legend-toggle");
    await until("the legends back", () => page.isVisible("#legend-a"));

    // 6d. The box's outline and the axes, against this test's own projection of the box with the
    // relayed camera: both sources made a constant opacity everywhere, so that the picture is the box
    // itself; the projected corners must enclose every lit pixel, the picture's silhouette lie on the
    // hull's edges, the outline be drawn on the projected edges and nowhere else, and the triad's
    // axes point as the camera sees x, y and z. In the default view and from +x.
    const sceneTfs = await iris(page, "s.scene.sources.map((src) => src.transfer_function)");
    const loadScene = async (name, doc) => {
      const file = join(opt.artifacts, name);
      writeFileSync(file, JSON.stringify(doc));
      await page.setInputFiles("#load-scene-file", file);
    };
    const settled = (what) => until(what, async () => {
      const f = await iris(page, "s.frame");
      if ((f.scale ?? 1) !== 1) return null;
      const a = await grab(page);
      await page.waitForTimeout(400);
      return changed(a, await grab(page)) < 0.0005 && (await iris(page, "s.frame.scale || 1")) === 1 ? a : null;
    }, 30000, 200);
    const solid = { points: [[0, 0.25, 0.45, 1], [1, 0.25, 0.45, 1]], opacity: 0.6 };
    await page.click("#reset-camera");
    await until("the oblique view relayed", async () => {
      const c = await iris(page, "s.scene.camera");
      return c && Math.abs(c.position[2] - c.focus[2]) > 1e-9 && Math.abs(c.position[0] - c.focus[0]) > 1e-9;
    });
    await loadScene("scene-solid.json", { sources: [{ transfer_function: solid }, { transfer_function: solid }] });
    await until("the solid transfer functions relayed", () => iris(page, "s.scene.sources.every((src) => src.transfer_function.opacity === 0.6)"));
    await settled("a settled frame of the solid box");
    const oblique = await checkOrientation(page, "default view");
    // On the page: the screenshot (the interface hidden, the outline and the axes stay) shows the
    // outline's white where the box's visible edges are.
    await page.locator("#viewport").focus();
    await page.keyboard.press("Shift+F11");
    const outlinePng = decodePng(await screenshot(page, "outline"));
    const samples = oblique.edges.filter((e) => !e.hidden).flatMap((e) => [0.25, 0.5, 0.75].map((t) => [e.a[0] + (e.b[0] - e.a[0]) * t, e.a[1] + (e.b[1] - e.a[1]) * t]))
      .filter(([x, y]) => x >= 2 && y >= 2 && x < outlinePng.w - 2 && y < outlinePng.h - 2);
    const white = samples.filter(([x, y]) => {
      for (let dy = -1; dy <= 1; ++dy) for (let dx = -1; dx <= 1; ++dx) if (Math.min(...outlinePng.rgb(Math.round(x) + dx, Math.round(y) + dy)) > 170) return true;
      return false;
    });
    check(white.length >= 0.9 * samples.length, `the screenshot shows the outline on the box's visible edges (${white.length} of ${samples.length} points white)`);
    check(await page.isVisible("#triad") && await page.isVisible("#outline"), "the outline and the axes stay when the interface is hidden (Shift+F11)");
    await page.keyboard.press("Shift+F11");
    await page.click('button.preset[data-view="+x"]');
    await until("the view from +x relayed", async () => {
      const c = await iris(page, "s.scene.camera");
      return c && c.position[0] - c.focus[0] > 0 && Math.abs(c.position[1] - c.focus[1]) < 1e-9;
    });
    await settled("a settled frame from +x");
    await checkOrientation(page, "from +x");
    // The outline is this browser's choice: off (the axes stay) and on again.
    await page.uncheck("#outline-toggle");
    check(await page.isHidden("#outline") && await page.isVisible("#triad"), "the Box outline box hides the outline, not the axes");
    await page.check("#outline-toggle");
    check(await page.isVisible("#outline"), "and shows it again");
    await page.click("#reset-camera");
    await loadScene("scene-back.json", { sources: sceneTfs.map((tf) => ({ transfer_function: tf })) });
    await until("the transfer functions back", async () => JSON.stringify(await iris(page, "s.scene.sources.map((src) => src.transfer_function)")) === JSON.stringify(sceneTfs));

    // 6e. The opacity curve's control points, over the histogram of the frame's values. A click adds a
    // point (the colours stay), a drag moves it, a double-click and Delete remove points; the
    // simulation's echo carries the points, the picture changes, the watcher's editor follows.
    const curve = "#tf-a canvas.tf-curve";
    const curveAt = (x, a) => page.evaluate(async ({ sel, x, a }) => {
      const { curveGeometry } = await import("/js/transfer.js");
      const c = document.querySelector(sel), r = c.getBoundingClientRect(), g = curveGeometry(c.width, c.height);
      const k = c.clientWidth / c.width;
      return [r.left + c.clientLeft + g.px(x) * k, r.top + c.clientTop + g.py(a) * k];
    }, { sel: curve, x, a });
    const echoPoints = () => iris(page, "(s.scene.sources[0].transfer_function.opacity || {}).points || null");
    const validEcho = (p) => Array.isArray(p) && p.length >= 2 && p.length <= 256 && p.every((q, i) => q.length === 2 && q.every((v) => v >= 0 && v <= 1) && (i === 0 || q[0] > p[i - 1][0]));
    const nearPoint = (p, x, a) => (p ?? []).find((q) => Math.abs(q[0] - x) < 0.012 && Math.abs(q[1] - a) < 0.025);
    await settled("a settled frame before the curve is edited");
    const beforeCurve = await grab(page);
    const colormapA = sceneTfs[0].colormap;
    await page.mouse.click(...(await curveAt(0.35, 0.9)));
    const added = await until("the echo with the point added at (0.35, 0.9)", async () => {
      const p = await echoPoints();
      return nearPoint(p, 0.35, 0.9) ? p : null;
    });
    check(validEcho(added) && (await iris(page, "s.scene.sources[0].transfer_function.colormap")) === colormapA,
      `a click on the curve adds a point: the echo carries ${added.length} points, x strictly increasing in [0, 1] (${JSON.stringify(added)}), colormap ${colormapA} kept`);
    const afterAdd = await until("a different picture with the point", async () => {
      await page.waitForTimeout(300);
      const img = await grab(page);
      return changed(beforeCurve, img) > MIN_CHANGED ? img : null;
    });
    check(true, `the point changed ${(changed(beforeCurve, afterAdd) * 100).toFixed(1)} % of the pixels`);
    await drag(await curveAt(0.35, 0.9), await curveAt(0.35, 0.15));
    const dragged = await until("the echo with the point moved to (0.35, 0.15)", async () => {
      const p = await echoPoints();
      return nearPoint(p, 0.35, 0.15) && !nearPoint(p, 0.35, 0.9) ? p : null;
    });
    check(validEcho(dragged) && dragged.length === added.length, `dragged down, the point is at ${JSON.stringify(nearPoint(dragged, 0.35, 0.15))} (${dragged.length} points)`);
    await until("a different picture with the point moved", async () => {
      await page.waitForTimeout(300);
      return changed(afterAdd, await grab(page)) > MIN_CHANGED;
    });
    check(true, "the picture follows the moved point");
    await until("the watcher's editor to show the points", async () =>
      JSON.stringify(await viewer.evaluate(() => JSON.parse(document.querySelector("#tf-a canvas.tf-curve").dataset.points))) === JSON.stringify(dragged));
    check(true, "the watcher's curve shows the same points");
    await screenshot(page, "curve-point");
    await page.mouse.dblclick(...(await curveAt(...nearPoint(dragged, 0.35, 0.15))));
    const fewer = await until("the echo without the point", async () => {
      const p = await echoPoints();
      return p && !nearPoint(p, 0.35, 0.15) && p.length === dragged.length - 1 ? p : null;
    });
    check(validEcho(fewer), `a double-click removes it (${fewer.length} points)`);
    // The keyboard: a click on a point chooses it, Delete removes it (two points stay in any case).
    const victim = fewer[1];
    await page.mouse.click(...(await curveAt(...victim)));
    await page.keyboard.press("Delete");
    const keyed = await until("the echo after Delete", async () => {
      const p = await echoPoints();
      return p && p.length === fewer.length - 1 && !p.some((q) => q[0] === victim[0]) ? p : null;
    });
    check(validEcho(keyed), `Delete removes the chosen point ${JSON.stringify(victim)} (${keyed.length} points)`);
    // The histogram behind the curve: the frame's counts of source A, on a log scale.
    const hist = await iris(page, "s.frame.ranges && s.frame.ranges[0].histogram");
    check(Array.isArray(hist) && hist.length === 64 && hist.every((c) => Number.isInteger(c) && c >= 0) && hist.some((c) => c > 0),
      `the frame carries source A's histogram (64 bins, ${hist.reduce((a, b) => a + b, 0)} cells)`);
    const drawnHist = await until("the editor's histogram of the frame shown", async () => {
      const text = await page.evaluate((sel) => document.querySelector(sel).dataset.histogram, curve);
      const shownHist = await iris(page, "s.frame.ranges[0].histogram");
      return text && text === shownHist.join(",") ? shownHist : null;
    });
    const bars = await page.evaluate(async ({ sel, counts }) => {
      const { curveGeometry, opacityAt, describe, HISTOGRAM_HEIGHT, HISTOGRAM_TINT } = await import("/js/transfer.js");
      const c = document.querySelector(sel), g = curveGeometry(c.width, c.height), px = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      const d = describe(window.iris.scene.sources[0].transfer_function);
      const at = (x, y) => [0, 1, 2].map((k) => px[(y * c.width + x) * 4 + k]);
      const most = Math.max(...counts), out = [];
      counts.forEach((n, b) => {
        const x = Math.round(g.left + (b + 0.5) * (g.width / counts.length));
        const curveY = g.py(opacityAt(d, (x + 0.5 - g.left) / g.width));
        // Rows 4 px below and above where this test expects the bar's top (log scale), clear of the curve.
        const top = g.top - (HISTOGRAM_HEIGHT * Math.log1p(n) * g.top) / Math.log1p(most);
        const rows = [Math.round(top + 4), Math.round(top - 4)];
        if (n === 0) rows.splice(0, 2, g.top - 6, 3);
        if (rows.some((y) => y < 1 || y >= g.top - 1 || Math.abs(y - curveY) < 6)) return;
        out.push({ b, n, inside: at(x, rows[0]), outside: at(x, rows[1]), tint: HISTOGRAM_TINT });
      });
      return out;
    }, { sel: curve, counts: drawnHist });
    const tinted = (b) => b.inside.every((v, k) => Math.abs(v - Math.round(b.outside[k] * (1 - b.tint[3]) + b.tint[k] * b.tint[3])) <= 6);
    const full = bars.filter((b) => b.n > 0), empty = bars.filter((b) => b.n === 0);
    const badFull = full.filter((b) => !tinted(b)), badEmpty = empty.filter((b) => !near(b.inside, b.outside, 3));
    check(full.length >= 5 && badFull.length === 0,
      `the histogram's bars rise to log(1 + count) (${full.length} bins checked 4 px below and above their tops${badFull.length ? `; not bins ${badFull.map((b) => `${b.b}: rgb(${b.inside}) over rgb(${b.outside})`).join(", ")}` : ""})`);
    if (empty.length) check(badEmpty.length === 0, `empty bins have no bar (${empty.length} checked)`);
    else say("(no empty bin clear of the curve to check)");
    // A ParaView colormap preset for source B, from a file: its colours and its opacity (Points).
    const preset = [{ Name: "Iris test", ColorSpace: "RGB", RGBPoints: [0, 0.1, 0.2, 0.9, 0.5, 0.9, 0.9, 0.2, 1, 0.9, 0.1, 0.1], Points: [0, 0, 0.5, 0, 0.3, 0.05, 0.5, 0, 1, 0.9, 0.5, 0] }];
    const presetFile = join(opt.artifacts, "preset.json");
    writeFileSync(presetFile, JSON.stringify(preset));
    const beforeImport = await grab(page);
    await page.setInputFiles("#tf-b .tf-import-file", presetFile);
    const pv = await until("the echo of the preset", () => iris(page, "s.scene.sources[1].transfer_function.paraview || null"));
    const pvPreset = Array.isArray(pv) ? pv[0] : pv;
    check(JSON.stringify(pvPreset.RGBPoints) === JSON.stringify(preset[0].RGBPoints) && JSON.stringify(pvPreset.Points) === JSON.stringify(preset[0].Points),
      "importing a ParaView preset sends its RGBPoints and Points, and the simulation keeps them");
    await until("a different picture with the preset", async () => {
      await page.waitForTimeout(300);
      return changed(beforeImport, await grab(page)) > MIN_CHANGED;
    });
    check((await page.evaluate(() => document.querySelector("#tf-b select").selectedOptions[0].textContent)) === "ParaView: Iris test", "the picture changes, and B's editor names the preset");
    await screenshot(page, "preset");
    await loadScene("scene-back.json", { sources: sceneTfs.map((tf) => ({ transfer_function: tf })) });
    await until("the transfer functions back", async () => JSON.stringify(await iris(page, "s.scene.sources.map((src) => src.transfer_function)")) === JSON.stringify(sceneTfs));

    // 7. While paused the time step stayed put (frames came, for the camera and the colours).
    await page.waitForTimeout(1500);  // a window in which the step must not move (not a bound)
    const stillStep = await iris(page, "s.frame.step");
    check(stillStep === pausedStep, `the time step stopped while paused (${pausedStep} → ${stillStep})`);
    check((await shownStep(page)) === pausedStep, "the read-out shows the paused step");

    // 8. Resume: the step advances again.
    await page.click("#pause");
    await until("SimState running", () => iris(page, "s.simState.paused === false"), 20000);
    const advanced = await until("the time step to advance", async () => {
      const s = await shownStep(page);
      return s !== null && s > pausedStep ? s : null;
    }, 60000);
    check(true, `resumed: the step advanced ${pausedStep} → ${advanced}`);
    await screenshot(page, "resumed");

    // Save image: the simulation sends a lossless PNG of the view, the browser downloads it.
    const [download] = await Promise.all([page.waitForEvent("download", { timeout: 20000 }), page.click("#save-image")]);
    const saved = join(opt.artifacts, "saved-image.png");
    await download.saveAs(saved);
    const bytes = readFileSync(saved);
    check(download.suggestedFilename().endsWith(".png") && bytes.subarray(0, 8).equals(Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a])),
      `Save image downloads a PNG from the simulation (${download.suggestedFilename()}, ${bytes.length} bytes)`);
    check(bytes.readUInt32BE(16) === frame0.width * (frame0.scale ?? 1) && bytes.readUInt32BE(20) === frame0.height * (frame0.scale ?? 1),
      `the PNG is the full image size (${bytes.readUInt32BE(16)}×${bytes.readUInt32BE(20)})`);
    // A watcher may save too, and gets the PNG however long the next frame takes (not the JPEG
    // shown after a few seconds).
    const [watched] = await Promise.all([viewer.waitForEvent("download", { timeout: 30000 }), viewer.click("#save-image")]);
    const watchedFile = join(opt.artifacts, "saved-by-watcher.png");
    await watched.saveAs(watchedFile);
    check(watched.suggestedFilename().endsWith(".png") && readFileSync(watchedFile).subarray(1, 4).toString() === "PNG",
      `a watcher's Save image downloads a PNG too (${watched.suggestedFilename()})`);

    // The panels fold to their read-outs (F11) and unfold again.
    await page.locator("#viewport").focus();
    await page.keyboard.press("F11");
    check(await page.locator(".panel.folded").count() === 5, "F11 folds all five panels");
    await screenshot(page, "folded");
    await page.keyboard.press("F11");
    check(await page.locator(".panel.folded").count() === 0, "F11 unfolds them again");

    const latency = await iris(page, "s.latencyMs");
    if (latency !== null) say(`steering → frame latency of the last command: ${latency.toFixed(0)} ms`);
    check(problems.length === 0, `no page errors and no malformed messages${problems.length ? `: ${problems.join("; ")}` : ""}`);
  } catch (e) {
    for (const [i, p] of browser.contexts().flatMap((c) => c.pages()).entries())
      await p.screenshot({ path: join(opt.artifacts, `failure-page${i + 1}.png`) }).catch(() => {});
    if (problems.length) say(`problems seen: ${problems.join("; ")}`);
    throw e;
  } finally {
    await browser.close();
  }
}

const timer = setTimeout(() => {
  say(`FAIL: the test ran past ${opt.timeoutS} s`);
  writeFileSync(join(opt.artifacts, "log.txt"), log.join("\n") + "\n");
  process.exit(1);
}, opt.timeoutS * 1000);

try {
  await run();
  say("PASS");
  writeFileSync(join(opt.artifacts, "log.txt"), log.join("\n") + "\n");
  clearTimeout(timer);
  process.exit(0);
} catch (e) {
  say(`FAIL: ${e instanceof Failure ? e.message : e.stack || e}`);
  writeFileSync(join(opt.artifacts, "log.txt"), log.join("\n") + "\n");
  clearTimeout(timer);
  process.exit(1);
}
