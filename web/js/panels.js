// The five control panels (thesis §6): F1–F5 fold one panel down to its compact read-out (CSS hides
// its ".full" parts and shows its ".readout"), F11 folds them all (or unfolds them all when all are
// folded), Shift+F11 hides the whole interface but the image. Each panel's header button does the
// same as its key. The state is kept for the next visit.

const STORAGE_KEY = "iris.panels";

export class Panels {
  constructor(root) {
    this.root = root;
    this.panels = [...root.querySelectorAll("[data-panel]")].sort((a, b) => a.dataset.panel - b.dataset.panel);
    for (const panel of this.panels) {
      const button = panel.querySelector(".panel-toggle");
      button?.addEventListener("click", () => this.toggle(Number(panel.dataset.panel)));
    }
    this.restore();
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
