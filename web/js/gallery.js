// The gallery of running simulations (thesis §6, F12): GET /api/simulations, one card per
// simulation; left/right arrows browse, Enter or a click connects.

const POLL_MS = 2000;

const isObject = (v) => v !== null && typeof v === "object" && !Array.isArray(v);

/** Checks one entry of /api/simulations (PROTOCOL §3); returns null when it is unusable. */
export function checkEntry(e) {
  if (!isObject(e) || typeof e.name !== "string" || e.name.length === 0 || e.name.length > 128) return null;
  const count = (v) => (Number.isSafeInteger(v) && v >= 0 ? v : null);
  return {
    name: e.name,
    width: count(e.width),
    height: count(e.height),
    step: count(e.step),
    state: ["running", "paused", "finished", "lost"].includes(e.state) ? e.state : "unknown",
    viewers: count(e.viewers),
    sources: Array.isArray(e.sources) ? e.sources.filter((s) => typeof s === "string").slice(0, 64) : [],
  };
}

export class Gallery {
  /** root: the gallery element; onConnect(name) when the user picks one. */
  constructor(root, onConnect) {
    this.root = root;
    this.list = root.querySelector(".gallery-list");
    this.status = root.querySelector(".gallery-status");
    this.onConnect = onConnect;
    this.entries = [];
    this.selected = 0;
    this.timer = null;
    this.current = null;
  }

  get visible() {
    return !this.root.hidden;
  }

  show() {
    this.root.hidden = false;
    this.refresh();
    clearInterval(this.timer);
    this.timer = setInterval(() => this.refresh(), POLL_MS);
    requestAnimationFrame(() => this.focusSelected());
  }

  hide() {
    this.root.hidden = true;
    clearInterval(this.timer);
    this.timer = null;
  }

  toggle() {
    if (this.visible) this.hide();
    else this.show();
  }

  /** The simulation being watched (marked in the list). */
  setCurrent(name) {
    this.current = name;
    this.render();
  }

  async refresh() {
    let data;
    try {
      const response = await fetch("/api/simulations", { cache: "no-store" });
      if (!response.ok) throw new Error(`HTTP ${response.status}`);
      data = await response.json();
    } catch (e) {
      this.status.textContent = `Cannot list simulations: ${e.message}`;
      return;
    }
    if (!Array.isArray(data)) {
      console.warn("iris: /api/simulations did not return a list");
      this.status.textContent = "The server's list is malformed.";
      return;
    }
    const entries = [];
    for (const raw of data) {
      const e = checkEntry(raw);
      if (e) entries.push(e);
      else console.warn("iris: ignoring a malformed simulation entry", raw);
    }
    const selectedName = this.entries[this.selected]?.name;
    this.entries = entries;
    const keep = entries.findIndex((e) => e.name === selectedName);
    this.selected = keep >= 0 ? keep : Math.min(this.selected, Math.max(0, entries.length - 1));
    this.status.textContent = entries.length
      ? `${entries.length} simulation${entries.length > 1 ? "s" : ""} — ←/→ to choose, Enter to connect`
      : "No simulation is running on this server yet.";
    this.render();
  }

  render() {
    const hadFocus = this.root.contains(document.activeElement);
    this.list.replaceChildren();
    this.entries.forEach((e, i) => {
      const card = document.createElement("li");
      card.className = "gallery-card";
      card.dataset.name = e.name;
      card.tabIndex = i === this.selected ? 0 : -1;
      card.setAttribute("role", "option");
      card.setAttribute("aria-selected", String(i === this.selected));
      if (e.name === this.current) card.classList.add("current");
      const size = e.width && e.height ? `${e.width}×${e.height}` : "";
      card.innerHTML = `<div class="card-name"></div>
        <div class="card-meta"><span class="card-state"></span> <span class="card-step"></span></div>
        <div class="card-meta card-size"></div><div class="card-meta card-sources"></div>`;
      card.querySelector(".card-name").textContent = e.name;
      const state = card.querySelector(".card-state");
      state.textContent = e.state;
      state.dataset.state = e.state;
      card.querySelector(".card-step").textContent = e.step !== null ? `step ${e.step}` : "";
      card.querySelector(".card-size").textContent =
        [size, e.viewers !== null ? `${e.viewers} viewer${e.viewers === 1 ? "" : "s"}` : ""].filter(Boolean).join(" · ");
      card.querySelector(".card-sources").textContent = e.sources.join(", ");
      card.addEventListener("click", () => {
        this.selected = i;
        this.onConnect(e.name);
      });
      card.addEventListener("focus", () => {
        this.selected = i;
      });
      this.list.append(card);
    });
    if (hadFocus) this.focusSelected();
  }

  focusSelected() {
    const card = this.list.children[this.selected];
    if (card) card.focus({ preventScroll: false });
  }

  /** Keys while the gallery is shown; returns true when used. */
  key(e) {
    if (!this.visible) return false;
    const n = this.entries.length;
    if (e.key === "ArrowRight" || e.key === "ArrowDown") {
      if (n) this.selected = (this.selected + 1) % n;
    } else if (e.key === "ArrowLeft" || e.key === "ArrowUp") {
      if (n) this.selected = (this.selected - 1 + n) % n;
    } else if (e.key === "Enter") {
      const entry = this.entries[this.selected];
      if (entry) this.onConnect(entry.name);
      else return false;
    } else if (e.key === "Escape") {
      this.hide();
    } else return false;
    this.render();
    this.focusSelected();
    return true;
  }
}
