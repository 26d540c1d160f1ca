#!/usr/bin/env node
// The browser client in a real browser, against a real iris-server and simulation (issue 5):
// Debian's Chromium, headless, driven by playwright-core.
//
//   node tests/web/browser_test.mjs --url http://127.0.0.1:8080 --sim NAME [--token T] [--artifacts DIR]
//
// or the same through IRIS_URL, IRIS_SIM, IRIS_TOKEN, IRIS_ARTIFACTS; CHROMIUM names the browser
// (default /usr/bin/chromium), IRIS_TEST_TIMEOUT_S the whole test's limit (default 240).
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
// request); fold the panels (F11).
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
    timeoutS: Number(process.env.IRIS_TEST_TIMEOUT_S || 240),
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
