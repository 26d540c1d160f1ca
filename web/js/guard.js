// While the user works a control, state relayed by the server (which lags behind) must not move it
// back. A Guard is "busy" during an interaction and for a moment after; state that arrives meanwhile
// is kept and applied when the guard falls quiet, so a refused change still ends up showing the truth.

export const QUIET_MS = 600;
const MAX_HOLD_MS = 30000;

export class Guard {
  constructor(quietMs = QUIET_MS) {
    this.quietMs = quietMs;
    this.last = -Infinity;
    this.holding = 0;
    this.holdStart = 0;
    this.deferred = null;
    this.timer = null;
  }

  /** The user changed something now. */
  touch() {
    this.last = performance.now();
  }

  /** A press (pointer down) starts or ends. */
  hold(active) {
    this.holding = Math.max(0, this.holding + (active ? 1 : -1));
    if (active) this.holdStart = performance.now();
    this.touch();
    if (!active) this.schedule();
  }

  busy() {
    const now = performance.now();
    // A press whose release got lost (a native popup took it) stops counting after a while.
    if (this.holding > 0 && now - this.holdStart > MAX_HOLD_MS) this.holding = 0;
    return this.holding > 0 || now - this.last < this.quietMs;
  }

  /** Runs fn now when quiet, else once the guard is quiet (only the latest fn is kept). */
  apply(fn) {
    if (!this.busy()) {
      this.deferred = null;
      fn();
      return;
    }
    this.deferred = fn;
    this.schedule();
  }

  schedule() {
    clearTimeout(this.timer);
    if (!this.deferred) return;
    const wait = Math.max(20, this.quietMs - (performance.now() - this.last));
    this.timer = setTimeout(() => {
      if (!this.deferred) return;
      if (this.busy()) this.schedule();
      else {
        const fn = this.deferred;
        this.deferred = null;
        fn();
      }
    }, wait);
  }

  /**
   * Watches a control element: input and key events count as interaction, and for a slider
   * (whose value moves while it is pressed) the whole press does.
   */
  watch(element) {
    if (element.type === "range") element.addEventListener("pointerdown", () => {
      this.hold(true);
      const up = () => {
        window.removeEventListener("pointerup", up, true);
        window.removeEventListener("pointercancel", up, true);
        this.hold(false);
      };
      window.addEventListener("pointerup", up, true);
      window.addEventListener("pointercancel", up, true);
    });
    element.addEventListener("input", () => this.touch());
    element.addEventListener("change", () => this.touch());
    element.addEventListener("keydown", () => this.touch());
    return element;
  }
}

/**
 * Coalesces calls to one per animation frame: send(value) keeps the latest value and calls
 * fn(value) on the next frame. flush() calls it now.
 */
export class Throttle {
  constructor(fn) {
    this.fn = fn;
    this.pending = false;
    this.value = undefined;
    this.frame = 0;
  }

  send(value) {
    this.value = value;
    if (this.pending) return;
    this.pending = true;
    this.frame = requestAnimationFrame(() => this.flush());
  }

  flush() {
    if (!this.pending) return;
    cancelAnimationFrame(this.frame);
    this.pending = false;
    this.fn(this.value);
  }
}
