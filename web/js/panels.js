// The five control panels (thesis §6): F1–F5 fold one panel down to its compact read-out (CSS hides
// its ".full" parts and shows its ".readout"), F11 folds them all (or unfolds them all when all are
// folded), Shift+F11 hides the whole interface but the image. Each panel's header button does the
// same as its key. A panel can be dragged by its header anywhere in the window (it leaves its column
// and floats there; the others close up), and "Reset layout" puts every panel back. The folding and
// the places are kept for the next visit.

const STORAGE_KEY = "iris.panels";
const PLACES_KEY = "iris.panels.places";
const DRAG_THRESHOLD_PX = 4;  // a press that moves less is a click (the header's button, a fold)

/**
 * A panel's top-left corner {left, top} moved so that the whole panel ({width, height}) lies inside
 * the window ({width, height}); a panel larger than the window keeps its top-left corner in it.
 */
export function clampPosition(pos, size, area) {
  const clamp = (v, hi) => Math.round(Math.min(Math.max(0, hi), Math.max(0, v)));
  const left = Number.isFinite(pos?.left) ? pos.left : 0, top = Number.isFinite(pos?.top) ? pos.top : 0;
  return { left: clamp(left, area.width - size.width), top: clamp(top, area.height - size.height) };
}

/** The places kept in storage: {panel number: {left, top}}, anything malformed dropped. */
export function parsePlaces(text) {
  let raw;
  try {
    raw = JSON.parse(text || "{}");
  } catch {
    return {};
  }
  const places = {};
  if (raw && typeof raw === "object" && !Array.isArray(raw))
    for (const [n, p] of Object.entries(raw))
      if (/^[1-5]$/.test(n) && p && Number.isFinite(p.left) && Number.isFinite(p.top)) places[n] = { left: p.left, top: p.top };
  return places;
}

export class Panels extends EventTarget {
  constructor(root) {
    super();
    this.root = root;
    this.panels = [...root.querySelectorAll("[data-panel]")].sort((a, b) => a.dataset.panel - b.dataset.panel);
    this.places = {};
    this.front = 1;
    for (const panel of this.panels) {
      const button = panel.querySelector(".panel-toggle");
      button?.addEventListener("click", () => this.toggle(Number(panel.dataset.panel)));
      this.makeDraggable(panel);
    }
    this.restore();
    // A moved panel stays inside the window when the window shrinks or the panel grows (unfolding).
    window.addEventListener("resize", () => this.clampAll());
    const observer = new ResizeObserver(() => this.clampAll());
    for (const panel of this.panels) observer.observe(panel);
  }

  panel(n) {
    return this.panels.find((p) => Number(p.dataset.panel) === n);
  }

  isFolded(n) {
    return this.panel(n)?.classList.contains("folded") ?? false;
  }

  setFolded(n, folded) {
    const panel = this.panel(n);
    if (!panel) return;
    panel.classList.toggle("folded", folded);
    const button = panel.querySelector(".panel-toggle");
    if (button) {
      button.setAttribute("aria-expanded", String(!folded));
      button.textContent = folded ? "▸" : "▾";
    }
    this.save();
  }

  toggle(n) {
    this.setFolded(n, !this.isFolded(n));
  }

  /** F11: fold all; when all are folded already, unfold all. */
  toggleAll() {
    const allFolded = this.panels.every((p) => p.classList.contains("folded"));
    for (const p of this.panels) this.setFolded(Number(p.dataset.panel), !allFolded);
  }

  /** Shift+F11: the image alone. */
  toggleInterface() {
    document.body.classList.toggle("ui-hidden");
  }

  // --- moving ----------------------------------------------------------------------------------------

  makeDraggable(panel) {
    const header = panel.querySelector("header");
    if (!header) return;
    header.classList.add("drag-handle");
    header.title = "Drag to move this panel (Reset layout in Rendering puts it back)";
    header.addEventListener("pointerdown", (e) => {
      if (e.button !== 0 || e.target.closest("button, input, select")) return;
      e.preventDefault();
      header.setPointerCapture(e.pointerId);
      const rect = panel.getBoundingClientRect();
      const drag = { id: e.pointerId, x: e.clientX, y: e.clientY, left: rect.left, top: rect.top, moving: false };
      const move = (ev) => {
        if (ev.pointerId !== drag.id) return;
        const dx = ev.clientX - drag.x, dy = ev.clientY - drag.y;
        if (!drag.moving && Math.hypot(dx, dy) < DRAG_THRESHOLD_PX) return;
        drag.moving = true;
        this.place(panel, { left: drag.left + dx, top: drag.top + dy });
      };
      const end = (ev) => {
        if (ev.pointerId !== drag.id) return;
        header.removeEventListener("pointermove", move);
        header.removeEventListener("pointerup", end);
        header.removeEventListener("pointercancel", end);
        if (drag.moving) this.savePlaces();
      };
      header.addEventListener("pointermove", move);
      header.addEventListener("pointerup", end);
      header.addEventListener("pointercancel", end);
    });
  }

  /** Floats a panel with its top-left corner at pos (clamped into the window). */
  place(panel, pos) {
    const width = panel.offsetWidth;  // before it leaves its column: floating keeps its width
    if (!panel.classList.contains("moved")) {
      panel.classList.add("moved");
      panel.style.width = `${width}px`;
    }
    panel.style.zIndex = String(++this.front);
    const at = clampPosition(pos, { width: panel.offsetWidth, height: panel.offsetHeight }, { width: window.innerWidth, height: window.innerHeight });
    panel.style.left = `${at.left}px`;
    panel.style.top = `${at.top}px`;
    this.places[panel.dataset.panel] = at;
  }

  clampAll() {
    for (const panel of this.panels) {
      if (!panel.classList.contains("moved")) continue;
      const at = this.places[panel.dataset.panel];
      const fit = clampPosition(at, { width: panel.offsetWidth, height: panel.offsetHeight }, { width: window.innerWidth, height: window.innerHeight });
      if (fit.left !== at.left || fit.top !== at.top) {
        panel.style.left = `${fit.left}px`;
        panel.style.top = `${fit.top}px`;
      }
    }
  }

  get moved() {
    return this.panels.some((p) => p.classList.contains("moved"));
  }

  /** Every panel back in its column. */
  resetLayout() {
    for (const panel of this.panels) {
      panel.classList.remove("moved");
      for (const k of ["left", "top", "width", "zIndex"]) panel.style[k] = "";
    }
    this.places = {};
    this.savePlaces();
  }

  savePlaces() {
    try {
      localStorage.setItem(PLACES_KEY, JSON.stringify(this.places));
    } catch {
      // storage unavailable: the places just are not kept
    }
    this.dispatchEvent(new Event("layout"));
  }

  save() {
    try {
      localStorage.setItem(STORAGE_KEY, JSON.stringify(this.panels.map((p) => p.classList.contains("folded"))));
    } catch {
      // storage unavailable (private mode): the state just is not kept
    }
  }

  restore() {
    let folded = [];
    try {
      folded = JSON.parse(localStorage.getItem(STORAGE_KEY) || "[]");
    } catch {
      folded = [];
    }
    this.panels.forEach((p, i) => this.setFolded(Number(p.dataset.panel), Array.isArray(folded) && folded[i] === true));
    let places = {};
    try {
      places = parsePlaces(localStorage.getItem(PLACES_KEY));
    } catch {
      places = {};
    }
    for (const [n, pos] of Object.entries(places)) {
      const panel = this.panel(Number(n));
      if (panel) this.place(panel, pos);
    }
    this.dispatchEvent(new Event("layout"));
  }

  /** Keys F1–F5 and F11; returns true when used. */
  key(e) {
    const m = /^F([1-5])$/.exec(e.key);
    if (m) {
      this.toggle(Number(m[1]));
      return true;
    }
    if (e.key === "F11") {
      if (e.shiftKey) this.toggleInterface();
      else this.toggleAll();
      return true;
    }
    return false;
  }
}
