// The Iris browser client: wires the connection, the live image, the camera controls, the panels and
// the gallery together (docs/CLIENT.md is the user guide, docs/PROTOCOL.md the contract).

import { Connection } from "./connection.js";
import { Msg, describeRanges } from "./protocol.js";
import { CameraControls } from "./controls.js";
import { DEFAULT_CAMERA, axisCamera, copyCamera, defaultCamera, length, sub } from "./camera.js";
import { TransferEditor } from "./transfer.js";
import { RangeControl } from "./range.js";
import { Legend, legendModel, rangeEntry } from "./legend.js";
import { SteeringControls } from "./steering.js";
import { Panels } from "./panels.js";
import { Gallery } from "./gallery.js";
import { Viewer, download } from "./viewer.js";
import { Guard, Throttle } from "./guard.js";
import { Orientation } from "./orientation.js";

const $ = (id) => document.getElementById(id);
const TOKEN_KEY = "iris.token";
const LEGEND_KEY = "iris.legend";
const OUTLINE_KEY = "iris.outline";

const app = {
  connection: new Connection(),
  viewer: new Viewer($("image")),
  simulation: null,   // the Simulation message's value
  scene: {},          // the last SceneState
  simState: {},       // the last SimState
  sources: [],
  camera: null,       // the local camera model
  cameraGuard: new Guard(),
  token: "",
  canSteer: false,
  saveRequest: null,
  lastLatency: null,
};

// --- token and URL ---------------------------------------------------------------------------------

function initialToken() {
  const fromUrl = new URLSearchParams(location.search).get("token");
  if (fromUrl) return fromUrl;
  try {
    return sessionStorage.getItem(TOKEN_KEY) || "";
  } catch {
    return "";
  }
}

function setToken(token) {
  app.token = token.trim();
  try {
    if (app.token) sessionStorage.setItem(TOKEN_KEY, app.token);
    else sessionStorage.removeItem(TOKEN_KEY);
  } catch {
    // no storage: the token lasts as long as the page
  }
  $("token").value = app.token;
}

// --- a view in the address: #scene=<the scene document, base64url JSON> -----------------------------

function encodeView(scene) {
  const bytes = new TextEncoder().encode(JSON.stringify(scene));
  let text = "";
  for (const b of bytes) text += String.fromCharCode(b);
  return btoa(text).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
}

function decodeView(text) {
  try {
    const binary = atob(text.replace(/-/g, "+").replace(/_/g, "/"));
    const doc = JSON.parse(new TextDecoder("utf-8", { fatal: true }).decode(Uint8Array.from(binary, (c) => c.charCodeAt(0))));
    return doc && typeof doc === "object" && !Array.isArray(doc) ? doc : null;
  } catch {
    return null;
  }
}

// The view a link brought, sent once the simulation's own scene has arrived (and the token allows).
const linked = new URLSearchParams(location.hash.slice(1)).get("scene");
app.linkedView = linked ? decodeView(linked) : null;
if (linked && !app.linkedView) console.warn("iris: ignoring a malformed #scene in the address");

function applyLinkedView() {
  if (!app.linkedView) return;
  const view = app.linkedView;
  app.linkedView = null;
  if (!app.canSteer) {
    toast("This link carries a view; applying it needs the steering token (?token=…). Showing the simulation's current view.");
    return;
  }
  if (steer(Msg.sceneUpdate(view))) toast("Applied the view of the link.");
}

function rememberViewInUrl(scene) {
  if (app.linkedView) return;  // not before the link's own view has been sent
  history.replaceState(null, "", `${location.pathname}${location.search}#scene=${encodeView(scene)}`);
}

function downloadScene() {
  if (!app.scene || !Object.keys(app.scene).length) {
    toast("No scene yet: connect to a simulation first.");
    return;
  }
  const step = app.viewer.current?.header.step ?? 0;
  const bytes = new TextEncoder().encode(JSON.stringify(app.scene, null, 2) + "\n");
  download(bytes, "application/json", fileName(step, "scene.json"));
  toast("Saved the scene document (iris-render --scene FILE, iris-sim --insitu.scene FILE).");
}

async function loadScene(file) {
  let doc;
  try {
    doc = JSON.parse(await file.text());
  } catch (e) {
    toast(`${file.name}: not JSON (${e.message})`, true);
    return;
  }
  if (!doc || typeof doc !== "object" || Array.isArray(doc)) {
    toast(`${file.name}: not a scene document (a JSON object)`, true);
    return;
  }
  // The simulation checks it with the scene's rules; a refusal comes back as an error.
  if (steer(Msg.sceneUpdate(doc))) toast(`Sent ${file.name} to the simulation.`);
}

function rememberSimInUrl(name) {
  const params = new URLSearchParams(location.search);
  params.set("sim", name);
  history.replaceState(null, "", `${location.pathname}?${params}`);
}

// --- steering -------------------------------------------------------------------------------------

function steer(msg) {
  if (!app.canSteer) {
    toast("View only: open the page with ?token=… or enter the steering token in the gallery (F12).");
    return false;
  }
  if (!app.connection.send(msg)) {
    toast("Not connected.");
    return false;
  }
  return true;
}

function setCanSteer(can) {
  app.canSteer = can;
  document.body.classList.toggle("view-only", !can);
  $("view-only").hidden = can || !app.connection.sim;
  steering.setEnabled(can && app.connection.isOpen);
  $("reset-camera").disabled = !(can && app.connection.isOpen && app.simulation?.area);
  editors.forEach((editor) => editor.setEnabled(can && app.connection.isOpen));
}

const steering = new SteeringControls(steer);

// Changes keys of source i (entry i of the scene's "sources"; an empty entry leaves source A as it is).
function steerSource(i, keys) {
  const sources = (app.scene.sources ?? []).length;
  if (i >= sources) {
    toast(i === 1 ? "Choose a source B first (F1)." : "The simulation has no source yet.");
    return false;
  }
  return steer(Msg.sceneUpdate({ sources: i === 0 ? [keys] : [{}, keys] }));
}
const editors = [0, 1].map((i) => new TransferEditor($(i === 0 ? "tf-a" : "tf-b"), i, (tf) => steerSource(i, { transfer_function: tf }), (why) => toast(why, true)));
const rangeControls = [0, 1].map((i) => new RangeControl($(i === 0 ? "range-a" : "range-b"), i, (range) => steerSource(i, { range })));

// A checkbox that switches an overlay on and off: this browser's choice, kept like the panels' folding.
function keptToggle(id, key, apply) {
  const box = $(id);
  try {
    box.checked = localStorage.getItem(key) !== "off";
  } catch {
    // no storage: on, as by default
  }
  apply(box.checked);
  box.addEventListener("change", () => {
    apply(box.checked);
    try {
      localStorage.setItem(key, box.checked ? "on" : "off");
    } catch {
      // not kept
    }
  });
}

// The legend over the image.
const legend = new Legend($("legends"));
keptToggle("legend-toggle", LEGEND_KEY, (on) => legend.setEnabled(on));

// --- orientation: the box's outline and the axes over the image ---------------------------------------

const orientation = new Orientation($("outline"), $("triad"));
keptToggle("outline-toggle", OUTLINE_KEY, (on) => orientation.setOutlineEnabled(on));

// The camera the renderer used: the scene's (projection included), or without one the renderer's
// default view of the box.
function renderedCamera() {
  const c = app.scene.camera;
  if (c && c.position && c.focus) return { ...DEFAULT_CAMERA, ...c };
  return resetCameraFor(app.simulation);
}

// Redrawn when a frame is shown: the SceneState that moves the camera comes before the frames
// rendered with it, so the scene's camera then is the picture's (but for a frame already on its
// way). Also when a SceneState is not followed by a frame within a second, and when the window changes.
function showOrientation() {
  const sim = app.simulation, header = app.viewer.current?.header;
  const camera = sim ? renderedCamera() : null;
  if (!camera) {
    orientation.draw(null);
    return;
  }
  const image = $("image");
  const frameW = header?.width ?? app.scene.image?.width ?? sim.width, frameH = header?.height ?? app.scene.image?.height ?? sim.height;
  orientation.draw({ camera, area: sim.area, frameW, frameH, imageW: image.width, imageH: image.height });
}
let orientationTimer = 0;
function showOrientationSoon() {
  clearTimeout(orientationTimer);
  orientationTimer = setTimeout(showOrientation, 1000);
}
window.addEventListener("resize", showOrientation);

// --- camera ----------------------------------------------------------------------------------------

function sceneCamera() {
  const c = app.scene.camera;
  if (c && c.position && c.focus) return { ...copyCamera({ ...DEFAULT_CAMERA, ...c }) };
  return resetCameraFor(app.simulation);
}

function resetCameraFor(sim) {
  if (!sim?.area) return null;
  const fov = app.scene.camera?.fov_y_deg ?? 45;
  return defaultCamera(sim.area, sim.width, sim.height, fov);
}

function areaDiagonal() {
  const a = app.simulation?.area;
  return a ? length(sub(a.slice(3), a.slice(0, 3))) : 0;
}

const cameraSender = new Throttle((kind) => {
  const c = app.camera;
  if (!c) return;
  if (kind.focus) steer(Msg.cameraFocalPoint(c.focus));
  steer(Msg.cameraPosition(c.position));
  pendingCameraKind = { focus: false };
});
let pendingCameraKind = { focus: false };

const controls = new CameraControls($("viewport"), {
  camera: () => app.camera,
  enabled: () => app.canSteer && app.connection.isOpen,
  move: (camera, kind) => {
    app.camera = camera;
    app.cameraGuard.touch();
    if (kind === "both") pendingCameraKind.focus = true;
    cameraSender.send(pendingCameraKind);
  },
  zoomLimits: () => {
    const d = areaDiagonal();
    return d > 0 ? [d * 0.02, d * 50] : [0, Infinity];
  },
  onInteraction: (active) => {
    app.cameraGuard.hold(active);
    if (!active) cameraSender.flush();
  },
});

function resetCamera(view = "oblique") {
  const sim = app.simulation;
  const c = view === "oblique" ? resetCameraFor(sim)
    : sim?.area ? axisCamera(sim.area, "xyz".indexOf(view[1]), view[0] === "+" ? 1 : -1, sim.width, sim.height, app.scene.camera?.fov_y_deg ?? 45)
    : null;
  if (!c) return;
  app.camera = c;
  app.cameraGuard.touch();
  steer(Msg.sceneUpdate({ camera: { position: c.position, focus: c.focus, up: c.up } }));
}

// --- incoming ---------------------------------------------------------------------------------------

function onSimulation(value) {
  const sim = { ...value, area: Array.isArray(value.area) && value.area.length === 6 ? value.area : null };
  app.simulation = sim;
  $("sim-name").textContent = sim.name;
  document.title = `Iris — ${sim.name}`;
  if (Array.isArray(sim.sources)) setSources(sim.sources);
  if (!app.viewer.current) {
    $("image").width = sim.width;
    $("image").height = sim.height;
  }
  if (!app.camera) app.camera = sceneCamera();
  const size = sim.area ? [0, 1, 2].map((a) => sim.area[a + 3] - sim.area[a]) : null;
  $("box-size").textContent = size ? `· box ${siLength(size)}` : "";
  setCanSteer(app.canSteer);
  showOrientation();
}

// The SI prefix that keeps 1–999 before the point (femto up to one).
function prefixFor(value) {
  let chosen = [1e-15, "f"];
  for (const p of [[1e-15, "f"], [1e-12, "p"], [1e-9, "n"], [1e-6, "µ"], [1e-3, "m"], [1, ""]]) if (Math.abs(value) >= p[0]) chosen = p;
  return chosen;
}
const siTime = (s) => {
  const [factor, prefix] = prefixFor(s);
  return `${(s / factor).toPrecision(3)} ${prefix}s`;
};
// x × y × z in one unit, the largest extent's.
const siLength = (size) => {
  const [factor, prefix] = prefixFor(Math.max(...size));
  return `${size.map((v) => (v / factor).toPrecision(3)).join(" × ")} ${prefix}m`;
};

function setSources(names) {
  app.sources = [...new Set(names)];
  steering.setSources(app.sources);
}

function onSceneState(scene) {
  app.scene = scene;
  applyLinkedView();
  rememberViewInUrl(scene);
  steering.showScene(scene);
  // The space around the image takes the scene's background too (the image is letterboxed).
  if (Array.isArray(scene.background))
    $("viewport").style.backgroundColor = `rgb(${scene.background.map((c) => Math.round(255 * c)).join(", ")})`;
  const sources = scene.sources ?? [];
  editors.forEach((editor, i) => {
    editor.setSourceName(sources[i]?.name ?? (i === 1 ? "none" : "—"));
    editor.root.classList.toggle("absent", !sources[i]);
    if (sources[i]?.transfer_function) editor.setFromScene(sources[i].transfer_function);
    rangeControls[i].root.classList.toggle("absent", !sources[i]);
    rangeControls[i].setFromScene(sources[i] ?? null);
  });
  app.cameraGuard.apply(() => {
    const c = sceneCamera();
    if (c) app.camera = c;
  });
  if (app.viewer.current) showOrientationSoon();
  else showOrientation();
}

function onSimState(st) {
  app.simState = { ...app.simState, ...st };
  steering.showSimState(app.simState);
  $("finished").hidden = !app.simState.finished;
  if (!app.viewer.current && typeof st.step === "number") $("step").textContent = String(st.step);
}

function onMessage(msg) {
  switch (msg.type) {
    case "Simulation": onSimulation(msg.value); break;
    case "SceneState": onSceneState(msg.value); break;
    case "SimState": onSimState(msg.value); break;
    case "AvailableDataSource":
      if (!app.sources.includes(msg.value)) setSources([...app.sources, msg.value]);
      break;
    case "Error":
      // A refused image request: save what is shown now instead of waiting for a PNG that will
      // not come.
      if (app.saveRequest && /^RequestImage:/.test(msg.message ?? "")) app.saveRequest.refused(msg.message);
      toast(`Server: ${msg.message}`, true);
      if (msg.source !== "simulation" && /token|not allowed|forbidden|view.?only/i.test(msg.message)) setCanSteer(false);
      break;
    case "Closed":
      toast(`Closed: ${msg.message ?? "the simulation ended"}`);
      $("finished").hidden = false;
      break;
    default:
      break;
  }
}

function onFrame(frame) {
  app.viewer.show(frame);
  const h = frame.header;
  if (app.saveRequest && h.format === "png" && h.request) {
    clearTimeout(app.saveRequest.timer);
    app.saveRequest = null;
    download(frame.bytes, frame.mime, fileName(h.step, "png"));
    toast("Saved the image (PNG).");
  }
}

function onShown(frame) {
  const h = frame.header;
  $("placeholder").hidden = true;
  $("step").textContent = String(h.step);
  $("sim-time").textContent = typeof h.time_s === "number" ? `t = ${siTime(h.time_s)}` : "";
  showRates();
  const t = h.timings ?? {};
  const ms = (k, label) => (typeof t[k] === "number" ? `${label} ${t[k].toFixed(1)}` : null);
  const parts = [ms("render_ms", "render"), ms("composite_ms", "composite"), ms("encode_ms", "encode"), ms("total_ms", "total")].filter(Boolean);
  const size = `${h.width}×${h.height}${h.scale > 1 ? ` (preview 1/${h.scale})` : ""} ${h.format}${h.quality ? ` q${h.quality}` : ""}`;
  const kb = typeof h.bytes === "number" ? ` · ${(h.bytes / 1024).toFixed(0)} KiB` : "";
  const dropped = h.dropped ? ` · dropped ${h.dropped}` : "";
  $("timings").textContent = `${parts.length ? parts.join(" · ") + " ms · " : ""}${size}${kb}${dropped}`;
  // The range each source was mapped with, and a word where a source is one value everywhere.
  const ranges = describeRanges(h);
  $("ranges").textContent = ranges.lines.join(" · ");
  $("constant-notice").textContent = ranges.notice;
  $("constant-notice").hidden = !ranges.notice;
  // The legends and the range controls follow the frame shown (its ranges and units), the legends
  // with the scene's transfer functions and weight; a legend is redrawn only when it changed.
  rangeControls.forEach((control, i) => control.setFrameRange(rangeEntry(h, app.scene, i)));
  legend.show(legendModel(h, app.scene, rangeControls.map((control) => control.lockedRange())));
  // The histogram of each source's values behind its opacity curve (none in older frames).
  editors.forEach((editor, i) => editor.setHistogram(rangeEntry(h, app.scene, i)?.histogram ?? null));
  clearTimeout(orientationTimer);
  showOrientation();
}

// The frame rates and this browser's cost per frame; the counters also go into the read-out's data
// attributes (totals since the page loaded: frames drawn and shown, decode and draw ms and encoded bytes summed), so
// that a benchmark reads the same numbers from the page that a user sees.
function showRates() {
  const v = app.viewer, h = v.current?.header ?? {};
  const fps = typeof h.fps === "number" ? `${h.fps.toFixed(1)} fps · ` : "";
  const ms = v.recentDrawMs();
  const el = $("fps");
  el.textContent = `${fps}${v.shownFps()} shown/s${ms === null ? "" : ` · draw ${ms.toFixed(1)} ms`}`;
  el.dataset.framesDrawn = String(v.drawn);
  el.dataset.framesShown = String(v.shown);
  el.dataset.decodeMs = v.decodeMs.toFixed(3);
  el.dataset.drawMs = v.drawMs.toFixed(3);
  el.dataset.bytes = String(v.bytes);
}

function onStatus({ state, reason, inMs, refused }) {
  if (refused) {
    const advice = "Enter the right token in the gallery (F12), or clear it to watch.";
    toast(`Not connected: ${reason}. ${advice}`, true);
    // The placeholder says so too, instead of waiting for a frame that will not come.
    if (!app.viewer.current) {
      $("placeholder").hidden = false;
      $("placeholder").textContent = `Not connected to ${app.connection.sim ?? "the simulation"}: ${reason}. ${advice}`;
    }
  } else if (state === "reconnecting" && reason && !app.viewer.current && app.connection.sim) {
    $("placeholder").textContent = `Waiting for the first frame of ${app.connection.sim}… (${reason}; trying again)`;
  }
  const label = {
    connecting: "connecting…",
    open: "connected",
    reconnecting: `reconnecting${inMs ? ` in ${(inMs / 1000).toFixed(1)} s` : ""}${reason ? ` (${reason})` : ""}`,
    closed: `disconnected${reason ? ` (${reason})` : ""}`,
  }[state];
  $("conn-state").textContent = label;
  $("conn-dot").dataset.state = state;
  if (state === "open") {
    app.scene = {};
    app.camera = null;
  }
  setCanSteer(!!app.token);
}

app.connection.addEventListener("status", (e) => onStatus(e.detail));
app.connection.addEventListener("message", (e) => onMessage(e.detail));
app.connection.addEventListener("frame", (e) => onFrame(e.detail));
app.connection.addEventListener("latency", (e) => {
  app.lastLatency = e.detail.ms;
  $("latency").textContent = `steering → frame ${e.detail.ms.toFixed(0)} ms`;
});
app.viewer.addEventListener("shown", (e) => onShown(e.detail));
app.viewer.addEventListener("presented", showRates);

// --- actions ---------------------------------------------------------------------------------------

function connect(name) {
  if (!name) return;
  app.simulation = null;
  app.scene = {};
  app.simState = {};
  app.camera = null;
  app.sources = [];
  steering.setSources([]);
  app.viewer.clear();
  legend.clear();
  orientation.draw(null);
  editors.forEach((editor) => editor.setHistogram(null));
  $("placeholder").hidden = false;
  $("placeholder").textContent = `Waiting for the first frame of ${name}…`;
  $("step").textContent = "—";
  $("finished").hidden = true;
  $("sim-name").textContent = name;
  rememberSimInUrl(name);
  gallery.setCurrent(name);
  gallery.hide();
  app.connection.connect(name, app.token);
  $("viewport").focus({ preventScroll: true });
}

function fileName(step, ext) {
  const name = (app.simulation?.name ?? app.connection.sim ?? "iris").replace(/[^A-Za-z0-9._-]/g, "_");
  return `${name}-step${String(step).padStart(6, "0")}.${ext}`;
}

function saveImage() {
  const current = app.viewer.current;
  const saveShown = () => {
    if (!app.viewer.current) {
      toast("No image to save yet.");
      return;
    }
    const f = app.viewer.current;
    download(f.bytes, f.mime, fileName(f.header.step, f.header.format === "png" ? "png" : "jpg"));
    toast(`Saved the image as shown (${f.header.format}).`);
  };
  if (current?.header.format === "png" || !app.connection.isOpen) {
    saveShown();
    return;
  }
  // Ask the simulation for a lossless frame (watchers may too). It comes with the next frame the
  // simulation renders, which on a slow run can take seconds: wait as long as the server does
  // (its image_request_timeout_ms, 10 s by default), or until it refuses, then save what is shown.
  clearTimeout(app.saveRequest?.timer);
  const giveUp = (why) => {
    clearTimeout(app.saveRequest?.timer);
    app.saveRequest = null;
    saveShown();
    if (why) toast(`No PNG (${why}); saved the image as shown.`, true);
  };
  app.saveRequest = { timer: setTimeout(() => giveUp("none came within 12 s"), 12000), refused: giveUp };
  toast("Asked the simulation for a lossless PNG of this view…");
  if (!app.connection.send(Msg.requestImage("png"))) giveUp();
}

let toastTimer = 0;
function toast(text, isError = false) {
  const el = $("toast");
  el.textContent = text;
  el.classList.toggle("error", isError);
  el.classList.add("shown");
  clearTimeout(toastTimer);
  toastTimer = setTimeout(() => el.classList.remove("shown"), 4000);
}

// --- panels, gallery, keyboard ----------------------------------------------------------------------

const panels = new Panels(document.getElementById("hud"));
const gallery = new Gallery($("gallery"), connect, () => app.token);
const showLayout = () => { $("reset-layout").disabled = !panels.moved; };
panels.addEventListener("layout", showLayout);
showLayout();
$("reset-layout").addEventListener("click", () => panels.resetLayout());

$("reset-camera").addEventListener("click", () => resetCamera());
$("download-scene").addEventListener("click", downloadScene);
$("load-scene").addEventListener("click", () => $("load-scene-file").click());
$("load-scene-file").addEventListener("change", (e) => {
  const file = e.target.files?.[0];
  e.target.value = "";
  if (file) loadScene(file);
});
$("copy-link").addEventListener("click", async () => {
  // Without the token: a link to share is not a key to steer.
  const params = new URLSearchParams(location.search);
  params.delete("token");
  const link = `${location.origin}${location.pathname}?${params}${location.hash}`;
  try {
    await navigator.clipboard.writeText(link);
    toast("Copied a link to this view (without the token).");
  } catch {
    toast(`The link to this view: ${link}`);
  }
});
for (const b of document.querySelectorAll("button.preset")) b.addEventListener("click", () => resetCamera(b.dataset.view));
$("save-image").addEventListener("click", saveImage);
$("open-gallery").addEventListener("click", () => gallery.show());
$("close-gallery").addEventListener("click", () => gallery.hide());
$("token-apply").addEventListener("click", () => {
  setToken($("token").value);
  if (app.connection.sim) connect(app.connection.sim);
  else setCanSteer(!!app.token);
});
$("token").addEventListener("keydown", (e) => {
  if (e.key === "Enter") {
    e.preventDefault();
    e.stopPropagation();
    setToken($("token").value);
    const selected = gallery.entries[gallery.selected]?.name ?? app.connection.sim;
    if (selected) connect(selected);
  }
});

const quality = $("quality"), adaptive = $("adaptive");
const sendQuality = new Throttle(() => app.connection.send(Msg.quality(Number(quality.value), adaptive.checked)));
quality.addEventListener("input", () => {
  $("quality-out").textContent = quality.value;
  sendQuality.send();
});
adaptive.addEventListener("change", () => sendQuality.send());

const isFormField = (el) => el instanceof HTMLElement && el.matches("input, select, textarea, [contenteditable]");

window.addEventListener("keydown", (e) => {
  if (e.key === "F12" || (e.key.toLowerCase() === "g" && !isFormField(e.target) && !e.ctrlKey && !e.metaKey && !e.altKey)) {
    e.preventDefault();
    gallery.toggle();
    return;
  }
  if (gallery.visible && !(e.target instanceof HTMLButtonElement) && gallery.key(e)) {
    e.preventDefault();
    return;
  }
  if (panels.key(e)) {
    e.preventDefault();
    return;
  }
  if (gallery.visible || isFormField(e.target) || e.ctrlKey || e.metaKey || e.altKey) return;
  if (controls.key(e)) {
    e.preventDefault();
    return;
  }
  if (e.key === " " && !(e.target instanceof HTMLButtonElement)) {
    e.preventDefault();
    steering.togglePause();
  } else if (e.key === "r" || e.key === "R") {
    resetCamera();
  } else if (e.key === "s" || e.key === "S") {
    saveImage();
  }
});

// --- start -------------------------------------------------------------------------------------------

setToken(initialToken());
setCanSteer(!!app.token);
steering.setEnabled(false);
const startSim = new URLSearchParams(location.search).get("sim");
if (startSim) connect(startSim);
else gallery.show();

// A read-only view for tests and the console: what is shown, not a way to steer.
window.iris = Object.freeze({
  get connected() { return app.connection.isOpen; },
  get canSteer() { return app.canSteer; },
  get simulation() { return app.simulation; },
  get scene() { return app.scene; },
  get simState() { return app.simState; },
  get camera() { return app.camera ? copyCamera(app.camera) : null; },
  get frame() { return app.viewer.current ? { ...app.viewer.current.header } : null; },
  get framesShown() { return app.viewer.drawn; },  // drawn into the canvas (#fps data-frames-shown counts refreshes that showed a new one)
  get latencyMs() { return app.lastLatency; },
  get stats() { return { ...app.connection.stats }; },
});
