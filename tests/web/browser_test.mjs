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
// second client's editor shows it too); the step stayed put; resume (the step advances); save
// the image (a PNG the simulation sends on request); fold the panels (F11).
// Screenshots of every step go to the artifacts folder. Exit 0 pass, 1 fail, 77 skipped (no browser).

import { existsSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { createRequire } from "node:module";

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

let shot = 0;
async function screenshot(page, name) {
  const file = join(opt.artifacts, `${String(++shot).padStart(2, "0")}-${name}.png`);
  await page.screenshot({ path: file });
  say(`screenshot ${file}`);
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
