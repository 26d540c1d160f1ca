// One WebSocket session with iris-server watching one simulation (docs/PROTOCOL.md §2).
//
// Events (EventTarget, each a CustomEvent whose detail is given):
//   "status"   {state: "connecting"|"open"|"closed"|"reconnecting", reason}
//   "message"  a validated text message object ({type, ...})
//   "frame"    {header, bytes, mime, receivedAt}
//   "latency"  {ms, seq}: time from sending a steering message to the first frame that applied it
// Malformed messages are logged with console.warn and dropped.

import { parseFrame, parseText, ANSWERED } from "./protocol.js";

const MAX_PENDING = 256;

export class Connection extends EventTarget {
  constructor() {
    super();
    this.ws = null;
    this.sim = null;
    this.token = "";
    this.closedByUs = false;
    this.simEnded = false;
    this.retry = 0;
    this.retryTimer = null;
    this.sentTimes = [];   // send times of messages not answered yet (Ack or Error), in order
    this.acked = [];       // [seq, sentAt] answered with Ack, waiting for a frame whose `applied` reaches seq
    this.lastSeq = 0;      // highest Ack seq seen
    this.lastApplied = 0;
    this.stats = { sent: 0, refused: 0, malformed: 0, frames: 0 };
  }

  get isOpen() {
    return this.ws !== null && this.ws.readyState === WebSocket.OPEN;
  }

  /** Opens a session; an open one is closed first. */
  connect(sim, token = "") {
    this.disconnect();
    this.sim = sim;
    this.token = token || "";
    this.closedByUs = false;
    this.simEnded = false;
    this.retry = 0;
    this.open();
  }

  disconnect() {
    this.closedByUs = true;
    clearTimeout(this.retryTimer);
    if (this.ws) {
      const ws = this.ws;
      this.ws = null;
      try {
        ws.close(1000, "client closed");
      } catch (e) {
        console.warn("iris: closing the WebSocket:", e);
      }
    }
  }

  url() {
    const scheme = location.protocol === "https:" ? "wss:" : "ws:";
    const params = new URLSearchParams({ sim: this.sim });
    if (this.token) params.set("token", this.token);
    return `${scheme}//${location.host}/ws?${params}`;
  }

  open() {
    this.emit("status", { state: this.retry ? "reconnecting" : "connecting" });
    let ws;
    try {
      ws = new WebSocket(this.url());
    } catch (e) {
      console.warn("iris: cannot open the WebSocket:", e);
      this.emit("status", { state: "closed", reason: String(e.message || e) });
      return;
    }
    ws.binaryType = "arraybuffer";
    this.ws = ws;
    this.sentTimes = [];
    this.acked = [];
    ws.onopen = () => {
      if (ws !== this.ws) return;
      this.retry = 0;
      this.emit("status", { state: "open" });
    };
    ws.onmessage = (event) => {
      if (ws !== this.ws) return;
      if (typeof event.data === "string") this.onText(event.data);
      else this.onBinary(event.data);
    };
    ws.onerror = () => {
      // The close event that follows carries what is known.
    };
    let opened = false;
    ws.addEventListener("open", () => { opened = true; });
    ws.onclose = async (event) => {
      if (ws !== this.ws) return;
      this.ws = null;
      let reason = event.reason || (event.code === 1006 ? "connection lost" : `closed (${event.code})`);
      if (!opened && !this.closedByUs) {
        // The browser does not tell why an upgrade was refused: ask the list whether the
        // simulation is there. If it is, the server refused us (403: the token).
        const listed = await this.isListed();
        if (this.ws !== null || this.closedByUs) return;  // connect() or disconnect() came meanwhile
        if (listed) {
          reason = this.token ? "the server refused the steering token" : "the server admits only clients with the token";
          this.emit("status", { state: "closed", reason, refused: true });
          return;
        }
        if (listed === false) reason = `no simulation named "${this.sim}" on the server`;
      }
      if (this.closedByUs || this.simEnded) {
        this.emit("status", { state: "closed", reason });
        return;
      }
      const delay = Math.min(10000, 500 * 2 ** Math.min(this.retry, 5));
      this.retry += 1;
      this.emit("status", { state: "reconnecting", reason, inMs: delay });
      this.retryTimer = setTimeout(() => this.open(), delay);
    };
  }

  /** Whether /api/simulations lists our simulation (true, false; null when the list is unreachable). */
  async isListed() {
    try {
      const response = await fetch("/api/simulations", { cache: "no-store" });
      if (!response.ok) return null;
      const list = await response.json();
      return Array.isArray(list) && list.some((e) => e && e.name === this.sim);
    } catch {
      return null;
    }
  }

  onText(text) {
    const parsed = parseText(text);
    if (!parsed.ok) {
      this.stats.malformed += 1;
      console.warn("iris: ignoring a malformed message:", parsed.error);
      return;
    }
    const msg = parsed.value;
    if (msg.type === "Ack") {
      const sentAt = this.sentTimes.shift();
      this.lastSeq = Math.max(this.lastSeq, msg.seq);
      if (sentAt !== undefined) {
        this.acked.push([msg.seq, sentAt]);
        if (this.acked.length > MAX_PENDING) this.acked.shift();
      }
    } else if (msg.type === "Error" && msg.source !== "simulation") {
      // (a simulation's own error lines answer none of this client's messages)
      this.sentTimes.shift();
      this.stats.refused += 1;
    } else if (msg.type === "Closed") {
      this.simEnded = true;
    }
    this.emit("message", msg);
  }

  onBinary(buffer) {
    const parsed = parseFrame(buffer);
    if (!parsed.ok) {
      this.stats.malformed += 1;
      console.warn("iris: ignoring a malformed frame:", parsed.error);
      return;
    }
    const frame = parsed.value;
    frame.receivedAt = performance.now();
    this.stats.frames += 1;
    const applied = frame.header.applied;
    if (applied !== undefined) {
      this.lastApplied = applied;
      while (this.acked.length && this.acked[0][0] <= applied) {
        const [seq, sentAt] = this.acked.shift();
        if (this.acked.length === 0 || this.acked[0][0] > applied)
          this.emit("latency", { ms: frame.receivedAt - sentAt, seq });
      }
    }
    this.emit("frame", frame);
  }

  /** Sends one message object; returns false when the session is not open. */
  send(msg) {
    if (!this.isOpen) return false;
    let text;
    try {
      text = JSON.stringify(msg);
    } catch (e) {
      console.warn("iris: cannot encode a message:", e);
      return false;
    }
    this.ws.send(text);
    this.stats.sent += 1;
    if (ANSWERED(msg.type)) {
      this.sentTimes.push(performance.now());
      if (this.sentTimes.length > MAX_PENDING) this.sentTimes.shift();
    }
    return true;
  }

  emit(type, detail) {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }
}
