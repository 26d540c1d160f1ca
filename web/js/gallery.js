// The gallery of running simulations (thesis §6, F12): GET /api/simulations, one card per
// simulation with its latest picture (GET /api/frame?sim=NAME), left/right arrows browse, Enter or a
// click connects. Both are fetched only while the gallery is open.

const POLL_MS = 2000;
const PICTURE_MS = 2500;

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
  /**
   * root: the gallery element; onConnect(name) when the user picks one; token(): the steering token
   * of the page ("" for none), shown to the server as a bearer, never put into an address.
   */
  constructor(root, onConnect, token = () => "") {
    this.root = root;
    this.list = root.querySelector(".gallery-list");
    this.status = root.querySelector(".gallery-status");
    this.onConnect = onConnect;
    this.token = token;
    this.entries = [];
    this.selected = 0;
    this.timer = null;
    this.pictureTimer = null;
    this.current = null;
    this.cards = new Map();  // name -> {card, img, note, url, loading}
  }

  get visible() {
    return !this.root.hidden;
  }

  show() {
    this.root.hidden = false;
    this.refresh(true);
    clearInterval(this.timer);
    this.timer = setInterval(() => this.refresh(), POLL_MS);
    clearInterval(this.pictureTimer);
    this.pictureTimer = setInterval(() => this.refreshPictures(), PICTURE_MS);
    requestAnimationFrame(() => this.focusSelected());
  }

  hide() {
    this.root.hidden = true;
    clearInterval(this.timer);
    clearInterval(this.pictureTimer);
    this.timer = null;
    this.pictureTimer = null;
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

  /** Fetches the list; the pictures too when `pictures`, and those of simulations new to the list. */
  async refresh(pictures = false) {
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
    const fresh = entries.some((e) => !this.cards.has(e.name));
    this.entries = entries;
    const keep = entries.findIndex((e) => e.name === selectedName);
    this.selected = keep >= 0 ? keep : Math.min(this.selected, Math.max(0, entries.length - 1));
    this.status.textContent = entries.length
      ? `${entries.length} simulation${entries.length > 1 ? "s" : ""} — ←/→ to choose, Enter to connect`
      : "No simulation is running on this server yet.";
    this.render();
    // On opening, and for a simulation that just appeared, the pictures now, not at the next round.
    if ((pictures || fresh) && this.visible) this.refreshPictures();
  }

  /** The card of a simulation, made once and kept (its picture stays while the list refreshes). */
  cardFor(name) {
    let c = this.cards.get(name);
    if (c) return c;
    const card = document.createElement("li");
    card.className = "gallery-card";
    card.dataset.name = name;
    card.setAttribute("role", "option");
    card.innerHTML = `<div class="card-picture"><img class="card-thumb" alt="" hidden><span class="card-nopic">no picture yet</span></div>
      <div class="card-name"></div>
      <div class="card-meta"><span class="card-state"></span> <span class="card-step"></span></div>
      <div class="card-meta card-size"></div><div class="card-meta card-sources"></div>`;
    card.querySelector(".card-name").textContent = name;
    const img = card.querySelector(".card-thumb");
    img.alt = `The latest picture of ${name}`;
    card.addEventListener("click", () => {
      const i = this.entries.findIndex((e) => e.name === name);
      if (i < 0) return;
      this.selected = i;
      this.onConnect(name);
    });
    card.addEventListener("focus", () => {
      const i = this.entries.findIndex((e) => e.name === name);
      if (i >= 0) this.selected = i;
    });
    c = { card, img, note: card.querySelector(".card-nopic"), picture: card.querySelector(".card-picture"), url: null, loading: false };
    this.cards.set(name, c);
    return c;
  }

  dropCard(name) {
    const c = this.cards.get(name);
    if (!c) return;
    if (c.url) URL.revokeObjectURL(c.url);
    c.card.remove();
    this.cards.delete(name);
  }

  render() {
    const hadFocus = this.root.contains(document.activeElement);
    const names = new Set(this.entries.map((e) => e.name));
    for (const name of [...this.cards.keys()]) if (!names.has(name)) this.dropCard(name);
    this.entries.forEach((e, i) => {
      const { card, picture } = this.cardFor(e.name);
      card.tabIndex = i === this.selected ? 0 : -1;
      card.setAttribute("aria-selected", String(i === this.selected));
      card.classList.toggle("current", e.name === this.current);
      // The picture's box keeps the simulation's aspect before (and without) a picture.
      if (e.width && e.height) picture.style.aspectRatio = `${e.width} / ${e.height}`;
      const size = e.width && e.height ? `${e.width}×${e.height}` : "";
      const state = card.querySelector(".card-state");
      state.textContent = e.state;
      state.dataset.state = e.state;
      card.querySelector(".card-step").textContent = e.step !== null ? `step ${e.step}` : "";
      card.querySelector(".card-size").textContent =
        [size, e.viewers !== null ? `${e.viewers} viewer${e.viewers === 1 ? "" : "s"}` : ""].filter(Boolean).join(" · ");
      card.querySelector(".card-sources").textContent = e.sources.join(", ");
      // Moved only when out of place: moving the focused card would take its focus.
      if (this.list.children[i] !== card) this.list.insertBefore(card, this.list.children[i] ?? null);
    });
    if (hadFocus && !this.root.contains(document.activeElement)) this.focusSelected();
  }

  /** Fetches the latest picture of every listed simulation (one request per card at a time). */
  refreshPictures() {
    for (const e of this.entries) this.fetchPicture(e.name);
  }

  async fetchPicture(name) {
    const c = this.cards.get(name);
    if (!c || c.loading) return;
    c.loading = true;
    try {
      const token = this.token();
      const response = await fetch(`/api/frame?sim=${encodeURIComponent(name)}`, {
        cache: "no-store",
        headers: token ? { Authorization: `Bearer ${token}` } : {},
      });
      if (!response.ok) {
        this.noPicture(c, response.status === 403 ? "no picture: the server shows it only with the steering token" : "no picture yet");
        return;
      }
      const blob = await response.blob();
      if (!/^image\/(jpeg|png)$/.test(blob.type)) {
        this.noPicture(c, "no picture yet");
        return;
      }
      const url = URL.createObjectURL(blob);
      const step = response.headers.get("X-Iris-Step");
      await this.showPicture(c, url, /^\d+$/.test(step ?? "") ? Number(step) : null);
    } catch {
      this.noPicture(c, "no picture yet");
    } finally {
      c.loading = false;
    }
  }

  /** Shows a picture once it has decoded; the previous one's object URL is given back then. */
  showPicture(c, url, step) {
    return new Promise((resolve) => {
      const probe = new Image();
      probe.onload = () => {
        const old = c.url;
        c.url = url;
        c.img.src = url;
        c.img.hidden = false;
        c.note.hidden = true;
        c.img.dataset.step = step === null ? "" : String(step);
        c.card.dataset.pictures = String(Number(c.card.dataset.pictures ?? 0) + 1);
        if (old) URL.revokeObjectURL(old);
        resolve();
      };
      probe.onerror = () => {
        URL.revokeObjectURL(url);
        this.noPicture(c, "no picture yet");
        resolve();
      };
      probe.src = url;
    });
  }

  noPicture(c, why) {
    if (c.url) URL.revokeObjectURL(c.url);
    c.url = null;
    c.img.removeAttribute("src");
    c.img.hidden = true;
    c.note.hidden = false;
    c.note.textContent = why;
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
