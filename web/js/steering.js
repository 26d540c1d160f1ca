// The steering controls of panels F1 (data sources, weighting), F3 (mode, iso value, background),
// F5 (six clipping sliders) and F4's pause / PNG writer toggles. Each control sends its message when
// the user moves it and shows what the relayed SceneState / SimState says otherwise (the server's
// state is the truth: several clients see the same).

import { Msg, MODES } from "./protocol.js";
import { Guard, Throttle } from "./guard.js";

const $ = (id) => document.getElementById(id);

const toHex = (rgb) => "#" + rgb.map((c) => Math.round(Math.min(1, Math.max(0, c)) * 255).toString(16).padStart(2, "0")).join("");
const fromHex = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16) / 255);

const AXES = ["x", "y", "z"];

export class SteeringControls {
  /** steer(msg): sends one steering message; returns false when it could not be sent. */
  constructor(steer) {
    this.steer = steer;
    this.sources = [];
    this.scene = {};
    this.buildSources();
    this.buildRendering();
    this.buildClipping();
    this.buildSimulation();
  }

  // --- F1: data sources and weighting -----------------------------------------------------------

  buildSources() {
    this.sourceA = $("source-a");
    this.sourceB = $("source-b");
    this.weighting = $("weighting");
    this.weightingOut = $("weighting-out");
    this.sourcesGuard = new Guard();
    this.weightGuard = new Guard();
    [this.sourceA, this.sourceB].forEach((el) => this.sourcesGuard.watch(el));
    this.weightGuard.watch(this.weighting);
    this.sourceA.addEventListener("change", () => {
      if (this.sourceA.value) this.steer(Msg.dataSourceA(this.sourceA.value));
    });
    this.sourceB.addEventListener("change", () => this.steer(Msg.dataSourceB(this.sourceB.value)));
    const sendWeight = new Throttle((w) => this.steer(Msg.weighting(w)));
    this.weighting.addEventListener("input", () => {
      this.weightingOut.textContent = Number(this.weighting.value).toFixed(2);
      sendWeight.send(Number(this.weighting.value));
      this.updateSourcesReadout();
    });
    this.weighting.addEventListener("change", () => sendWeight.flush());
  }

  /** The names the simulation offers (Simulation.sources and AvailableDataSource). */
  setSources(names) {
    this.sources = [...new Set(names)];
    const fill = (select, withNone) => {
      const value = select.value;
      select.replaceChildren();
      if (withNone) select.append(new Option("none", ""));
      for (const n of this.sources) select.append(new Option(n, n));
      select.value = value;
    };
    fill(this.sourceA, false);
    fill(this.sourceB, true);
    this.showSources();
  }

  showSources() {
    const s = this.scene.sources ?? [];
    this.sourcesGuard.apply(() => {
      const ensure = (select, name) => {
        if (name && ![...select.options].some((o) => o.value === name)) select.append(new Option(name, name));
        select.value = name ?? "";
      };
      ensure(this.sourceA, s[0]?.name ?? "");
      ensure(this.sourceB, s[1]?.name ?? "");
      this.updateSourcesReadout();
    });
    if (typeof this.scene.weight_a === "number")
      this.weightGuard.apply(() => {
        this.weighting.value = String(this.scene.weight_a);
        this.weightingOut.textContent = this.scene.weight_a.toFixed(2);
        this.updateSourcesReadout();
      });
  }

  updateSourcesReadout() {
    const w = Number(this.weighting.value);
    const a = this.sourceA.value || "—", b = this.sourceB.value;
    $("sources-readout").textContent = b ? `A ${a} ${Math.round(w * 100)} % · B ${b} ${Math.round((1 - w) * 100)} %` : `A ${a}`;
  }

  // --- F3: mode, iso value, background ----------------------------------------------------------

  buildRendering() {
    this.modeInputs = [...document.querySelectorAll('input[name="mode"]')];
    this.iso = $("iso");
    this.isoOut = $("iso-out");
    this.background = $("background");
    this.backgroundOut = $("background-out");
    this.modeGuard = new Guard();
    this.isoGuard = new Guard();
    this.backgroundGuard = new Guard();
    this.modeInputs.forEach((el) => {
      this.modeGuard.watch(el);
      el.addEventListener("change", () => {
        if (el.checked && MODES.includes(el.value)) this.steer(Msg.mode(el.value));
        this.updateRenderReadout();
      });
    });
    this.isoGuard.watch(this.iso);
    const sendIso = new Throttle((v) => this.steer(Msg.isoValue(v)));
    this.iso.addEventListener("input", () => {
      this.isoOut.textContent = Number(this.iso.value).toFixed(3);
      sendIso.send(Number(this.iso.value));
      this.updateRenderReadout();
    });
    this.iso.addEventListener("change", () => sendIso.flush());
    this.backgroundGuard.watch(this.background);
    const sendBackground = new Throttle((rgb) => this.steer(Msg.background(rgb)));
    this.background.addEventListener("input", () => {
      this.backgroundOut.textContent = this.background.value;
      sendBackground.send(fromHex(this.background.value));
      this.updateRenderReadout();
    });
    this.background.addEventListener("change", () => sendBackground.flush());
  }

  showRendering() {
    const s = this.scene;
    if (MODES.includes(s.mode)) this.modeGuard.apply(() => {
      for (const el of this.modeInputs) el.checked = el.value === s.mode;
      this.updateRenderReadout();
    });
    if (typeof s.iso_value === "number") this.isoGuard.apply(() => {
      this.iso.value = String(s.iso_value);
      this.isoOut.textContent = s.iso_value.toFixed(3);
      this.updateRenderReadout();
    });
    if (Array.isArray(s.background)) this.backgroundGuard.apply(() => {
      this.background.value = toHex(s.background);
      this.backgroundOut.textContent = this.background.value;
      this.updateRenderReadout();
    });
  }

  mode() {
    return this.modeInputs.find((el) => el.checked)?.value ?? "alpha";
  }

  updateRenderReadout() {
    const el = $("render-readout");
    el.replaceChildren();
    const swatch = document.createElement("span");
    swatch.className = "swatch";
    swatch.style.background = this.background.value;
    swatch.title = `background ${this.background.value}`;
    const mode = this.mode();
    el.append(`${mode}${mode === "iso" ? ` ${Number(this.iso.value).toFixed(2)}` : ""} · background `, swatch);
  }

  // --- F5: six clipping sliders -------------------------------------------------------------------

  buildClipping() {
    const grid = $("clip-grid");
    this.clipGuard = new Guard();
    this.clip = { min: [0, 0, 0], max: [1, 1, 1] };
    this.clipInputs = { min: [], max: [] };
    const send = new Throttle(() => this.steer(Msg.clipping([...this.clip.min, ...this.clip.max])));
    AXES.forEach((axis, i) => {
      for (const side of ["min", "max"]) {
        const row = document.createElement("div");
        row.className = "slider-row";
        const id = `clip-${side}-${axis}`;
        row.innerHTML = `<label for="${id}">${axis} ${side === "min" ? "−" : "+"}</label>
          <input type="range" id="${id}" min="0" max="1" step="0.005" value="${side === "min" ? 0 : 1}"
            aria-label="Clip the ${side === "min" ? "negative" : "positive"} ${axis} side">
          <output for="${id}">${side === "min" ? "0.00" : "1.00"}</output>`;
        grid.append(row);
        const input = row.querySelector("input");
        this.clipGuard.watch(input);
        this.clipInputs[side][i] = input;
        input.addEventListener("input", () => {
          const v = Number(input.value);
          this.clip[side][i] = v;
          // min ≤ max: the other slider of the axis gives way.
          if (side === "min" && v > this.clip.max[i]) this.clip.max[i] = v;
          if (side === "max" && v < this.clip.min[i]) this.clip.min[i] = v;
          this.renderClip();
          send.send();
        });
        input.addEventListener("change", () => send.flush());
      }
    });
  }

  showClipping() {
    const c = this.scene.clip;
    if (!c) return;
    this.clipGuard.apply(() => {
      if (Array.isArray(c.min)) this.clip.min = [...c.min];
      if (Array.isArray(c.max)) this.clip.max = [...c.max];
      this.renderClip();
    });
  }

  renderClip() {
    const parts = [];
    AXES.forEach((axis, i) => {
      for (const side of ["min", "max"]) {
        const input = this.clipInputs[side][i];
        input.value = String(this.clip[side][i]);
        input.nextElementSibling.textContent = this.clip[side][i].toFixed(2);
      }
      if (this.clip.min[i] > 0 || this.clip.max[i] < 1) parts.push(`${axis} ${this.clip.min[i].toFixed(2)}–${this.clip.max[i].toFixed(2)}`);
    });
    $("clip-readout").textContent = parts.length ? parts.join(" · ") : "none";
  }

  // --- F4: pause / play, PNG writer ---------------------------------------------------------------

  buildSimulation() {
    this.pause = $("pause");
    this.pngWriter = $("png-writer");
    this.paused = false;
    this.pause.addEventListener("click", () => this.togglePause());
    this.pngWriter.addEventListener("change", () => {
      if (!this.steer(Msg.pngWriter(this.pngWriter.checked))) this.pngWriter.checked = !this.pngWriter.checked;
    });
  }

  togglePause() {
    if (this.pause.disabled) return;
    this.steer(this.paused ? Msg.play() : Msg.pause());
  }

  showSimState(st) {
    if (typeof st.paused === "boolean") {
      this.paused = st.paused;
      this.pause.textContent = st.paused ? "Play" : "Pause";
      this.pause.setAttribute("aria-pressed", String(st.paused));
      $("paused-state").textContent = st.paused ? "paused" : "running";
    }
    if (st.finished === true) $("paused-state").textContent = "finished";
    if (typeof st.png_writer === "boolean") this.pngWriter.checked = st.png_writer;
  }

  // --- all -----------------------------------------------------------------------------------------

  /** A relayed SceneState: the whole document. */
  showScene(scene) {
    this.scene = scene;
    this.showSources();
    this.showRendering();
    this.showClipping();
  }

  setEnabled(enabled) {
    // .local-control: a control of this page's own display (the legend), never steering.
    for (const el of document.querySelectorAll(".steer input:not(.local-control), .steer select, .steer-control")) el.disabled = !enabled;
  }
}
