#!/usr/bin/env node
// Frames per second a browser shows while the camera orbits a paused simulation (issue 5's
// "frames per second delivered to a browser at 1920×1080"), in Debian's Chromium, headless, driven
// by playwright-core, against a running iris-server and simulation.
//
//   node bench/web/fps.mjs --url http://127.0.0.1:8080 --sim NAME --token T [--seconds 10]
//        [--fixed] [--rate 120] [--viewport 1920x1080] [--json] [--artifacts DIR]
//
// Opens the client, connects, pauses (the Pause button), with --fixed unticks "adaptive" (full-size
// frames while the camera moves), then drags with the left button for S seconds (pointer moves at
// --rate per second, back and forth so the orbit goes on), and reads the page's own counters from
// the frame-rate read-out's data attributes (#fps: frames drawn, frames shown — display refreshes
// that showed a new frame —, decode and draw ms summed) once a second. Afterwards it puts back what
// it changed (adaptive, pause) and prints one line (and one JSON line with --json):
//   shown/s  over the whole orbit, and the median and range over its 1-s windows: what the page displayed
//   decode + draw ms per frame, measured in the page (createImageBitmap, drawImage): the mean, and
//   the median over the windows that drew frames; and the browser's ceiling: min(display refresh,
//   1000 / that median) frames per second, the rate it could show if frames came faster than the
//   simulation sends them here.
// CHROMIUM names the browser (default /usr/bin/chromium). Exit 0, 1 on failure, 2 on bad flags.

import { existsSync, mkdirSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { createRequire } from "node:module";

const here = dirname(fileURLToPath(import.meta.url));

function fail(line, code = 1) {
  console.error(`fps.mjs: ${line}`);
  process.exit(code);
}

function options() {
  const args = process.argv.slice(2);
  const o = { url: "", sim: "", token: "", seconds: 10, rate: 120, fixed: false, json: false, width: 1920, height: 1080, artifacts: "" };
  for (let i = 0; i < args.length; ++i) {
    const a = args[i];
    const value = () => {
      if (i + 1 >= args.length) fail(`${a} needs a value`, 2);
      return args[++i];
    };
    const number = (lo, hi) => {
      const text = value(), v = Number(text);
      if (!Number.isFinite(v) || v < lo || v > hi) fail(`${a} ${text}: expected a number in ${lo}…${hi}`, 2);
      return v;
    };
    if (a === "--help") {
      console.log("usage: fps.mjs --url URL --sim NAME --token T [--seconds S] [--fixed] [--rate HZ] [--viewport WxH] [--json] [--artifacts DIR]");
      process.exit(0);
    } else if (a === "--url") o.url = value().replace(/\/$/, "");
    else if (a === "--sim") o.sim = value();
    else if (a === "--token") o.token = value();
    else if (a === "--seconds") o.seconds = Math.floor(number(2, 3600));
    else if (a === "--rate") o.rate = number(1, 1000);
    else if (a === "--fixed") o.fixed = true;
    else if (a === "--json") o.json = true;
    else if (a === "--artifacts") o.artifacts = resolve(value());
    else if (a === "--viewport") {
      const text = value(), m = /^(\d+)x(\d+)$/.exec(text);
      if (!m || Number(m[1]) < 64 || Number(m[2]) < 64) fail(`--viewport ${text}: expected WIDTHxHEIGHT`, 2);
      o.width = Number(m[1]);
      o.height = Number(m[2]);
    } else fail(`unknown option ${a}`, 2);
  }
  if (!o.url || !o.sim || !o.token) fail("--url, --sim and --token are required (steering needs the token)", 2);
  return o;
}

const opt = options();
const chromiumPath = process.env.CHROMIUM || "/usr/bin/chromium";
if (!existsSync(chromiumPath)) fail(`no Chromium at ${chromiumPath}`);
let chromium;
try {
  const require = createRequire(join(here, "../../web/package.json"));
  ({ chromium } = require("playwright-core"));
} catch (e) {
  fail(`playwright-core is not installed (run npm ci in web/): ${e.message}`);
}

const sleep = (ms) => new Promise((r) => setTimeout(r, Math.max(0, ms)));

async function until(what, fn, timeoutMs) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const v = await fn().catch(() => null);
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out after ${timeoutMs / 1000} s waiting for ${what}`);
    await sleep(100);
  }
}

// The page's counters, as its read-out carries them, with the page's clock.
const counters = (page) =>
  page.evaluate(() => {
    const d = document.getElementById("fps").dataset;
    return {
      t: performance.now(),
      drawn: Number(d.framesDrawn ?? 0),
      shown: Number(d.framesShown ?? 0),
      decodeMs: Number(d.decodeMs ?? 0),
      drawMs: Number(d.drawMs ?? 0),
      bytes: Number(d.bytes ?? 0),
    };
  });

// Display refreshes per second the page gets (requestAnimationFrame over one second).
const refreshRate = (page) =>
  page.evaluate(() => new Promise((done) => {
    const t0 = performance.now();
    let n = 0;
    const tick = () => {
      n += 1;
      const t = performance.now() - t0;
      if (t < 1000) requestAnimationFrame(tick);
      else done((n * 1000) / t);
    };
    requestAnimationFrame(tick);
  }));

const paused = async (page) => (await page.textContent("#pause")).trim() === "Play";

function median(values) {
  const s = [...values].sort((a, b) => a - b), n = s.length;
  return n % 2 ? s[(n - 1) / 2] : (s[n / 2 - 1] + s[n / 2]) / 2;
}

async function run() {
  const browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
  });
  try {
    const context = await browser.newContext({ viewport: { width: opt.width, height: opt.height } });
    const page = await context.newPage();
    const problems = [];
    page.on("pageerror", (e) => problems.push(e.message));
    await page.goto(`${opt.url}/?sim=${encodeURIComponent(opt.sim)}&token=${encodeURIComponent(opt.token)}`);
    await until("the first frame", async () => (await counters(page)).drawn > 0, 60000);

    const pausedBefore = await paused(page);
    if (!pausedBefore) {
      await page.click("#pause");
      await until("the simulation to pause", () => paused(page), 20000);
    }
    const adaptiveBefore = await page.isChecked("#adaptive");
    if (opt.fixed && adaptiveBefore) await page.uncheck("#adaptive");
    await sleep(1500);  // frames of steps before the pause, and of the old settings, pass
    const refresh = await refreshRate(page);

    const box = await page.locator("#viewport").boundingBox();
    const cx = box.x + box.width / 2, cy = box.y + box.height / 2, reach = Math.min(300, box.width / 3);
    await page.mouse.move(cx, cy);
    await page.mouse.down({ button: "left" });
    const samples = [await counters(page)];
    const start = Date.now(), tick = 1000 / opt.rate;
    let x = cx, direction = 1, moves = 0, nextSample = start + 1000;
    while (samples.length <= opt.seconds) {
      x += 2 * direction;
      if (Math.abs(x - cx) >= reach) direction = -direction;
      await page.mouse.move(x, cy + 0.25 * (x - cx));  // mostly yaw, a little pitch
      moves += 1;
      if (Date.now() >= nextSample) {
        samples.push(await counters(page));
        nextSample += 1000;
      }
      await sleep(start + moves * tick - Date.now());
    }
    await page.mouse.up({ button: "left" });
    const header = await page.evaluate(() => (window.iris && window.iris.frame ? { ...window.iris.frame } : null));
    if (opt.artifacts) {
      mkdirSync(opt.artifacts, { recursive: true });
      await page.screenshot({ path: join(opt.artifacts, "fps-orbit.png") });
    }
    if (opt.fixed && adaptiveBefore) await page.check("#adaptive");
    if (!pausedBefore) await page.click("#pause");
    await sleep(300);  // the restoring messages leave before the page closes
    if (problems.length) throw new Error(`page errors: ${problems.join("; ")}`);

    const windows = [], costs = [];
    for (let i = 1; i < samples.length; ++i) {
      const a = samples[i - 1], b = samples[i], dt = (b.t - a.t) / 1000;
      windows.push((b.shown - a.shown) / dt);
      if (b.drawn > a.drawn) costs.push((b.decodeMs - a.decodeMs + b.drawMs - a.drawMs) / (b.drawn - a.drawn));
    }
    const first = samples[0], last = samples[samples.length - 1];
    const seconds = (last.t - first.t) / 1000;
    const drawn = last.drawn - first.drawn;
    if (drawn < 1 || !header) throw new Error(`no frame was drawn while orbiting for ${opt.seconds} s`);
    const decodeMs = (last.decodeMs - first.decodeMs) / drawn, drawMs = (last.drawMs - first.drawMs) / drawn;
    // The ceiling takes the median of the windows' costs: other work on the machine (the simulation
    // rendering the next frame, other processes) lands on a few frames and would weigh on a mean.
    const cost = median(costs);
    const decodeBound = 1000 / cost;
    const ceiling = Math.min(refresh, decodeBound);
    const scale = header.scale ?? 1;
    const result = {
      seconds: Number(seconds.toFixed(2)),
      viewport: `${opt.width}x${opt.height}`,
      shown_per_s: (last.shown - first.shown) / seconds,
      shown_median: median(windows),
      shown_min: Math.min(...windows),
      shown_max: Math.max(...windows),
      windows: windows.map((w) => Number(w.toFixed(2))),
      drawn_per_s: drawn / seconds,
      frames_drawn: drawn,
      decode_ms: decodeMs,
      draw_ms: drawMs,
      cost_ms_median: cost,
      cost_ms_windows: costs.map((c) => Number(c.toFixed(2))),
      ceiling_fps: ceiling,
      decode_bound_fps: decodeBound,
      refresh_hz: refresh,
      frame: `${header.width}x${header.height}`,
      image: `${header.width * scale}x${header.height * scale}`,
      format: header.format,
      quality: header.quality,
      bytes_mean: (last.bytes - first.bytes) / drawn,
      fixed: opt.fixed,
      pointer_moves_per_s: moves / ((Date.now() - start) / 1000),
    };
    const f = (v, d = 1) => v.toFixed(d);
    console.log(`browser fps over ${f(seconds)} s (viewport ${result.viewport}): shown ${f(result.shown_per_s, 2)}/s ` +
      `(1-s windows: median ${f(result.shown_median)}, min ${f(result.shown_min)}, max ${f(result.shown_max)}); drawn ${f(result.drawn_per_s, 2)}/s; ` +
      `decode ${f(decodeMs, 2)} + draw ${f(drawMs, 2)} ms mean per frame, median ${f(cost, 2)} over the windows ` +
      `(${drawn} frames of ${result.image}, ${result.frame} ${result.format} q${result.quality}, ${f(result.bytes_mean, 0)} bytes mean) ` +
      `-> ceiling ${f(ceiling)} fps = min(refresh ${f(refresh)} Hz, 1000/median ${f(decodeBound)})`);
    if (opt.json) console.log(JSON.stringify(result));
  } finally {
    await browser.close();
  }
}

try {
  await run();
} catch (e) {
  fail(e.message);
}
