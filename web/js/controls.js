// Mouse and keyboard camera controls (thesis §6): left drag orbits around the focal point, middle
// drag pans, right drag (or the wheel) zooms; arrow keys orbit, Shift+arrows pan, +/- zoom.
// Shift+left drag pans and Ctrl+left drag zooms, for touchpads and one-button mice.

import { orbit, pan, zoom } from "./camera.js";

const ORBIT_RADIANS_PER_PIXEL = 0.006;
const KEY_ORBIT = (5 * Math.PI) / 180;
const KEY_PAN_PIXELS = 24;
const KEY_ZOOM = 1.1;

/**
 * element: the image's element (pointer input); options:
 *   camera(): the current local camera, or null when there is none to move
 *   move(camera, kind): the new camera; kind "position" (orbit, zoom) or "both" (pan moves the focus too)
 *   enabled(): whether steering is allowed now
 *   zoomLimits(): [min, max] distance to the focus
 *   onInteraction(active): called with true when a drag starts, false when it ends
 */
export class CameraControls {
  constructor(element, options) {
    this.element = element;
    this.options = options;
    this.drag = null;
    element.addEventListener("pointerdown", (e) => this.onDown(e));
    element.addEventListener("pointermove", (e) => this.onMove(e));
    element.addEventListener("pointerup", (e) => this.onUp(e));
    element.addEventListener("pointercancel", (e) => this.onUp(e));
    element.addEventListener("lostpointercapture", (e) => this.onUp(e));
    element.addEventListener("wheel", (e) => this.onWheel(e), { passive: false });
    element.addEventListener("contextmenu", (e) => e.preventDefault());
    element.addEventListener("auxclick", (e) => e.preventDefault());
  }

  ready() {
    return this.options.enabled() && this.options.camera() !== null;
  }

  imageHeight() {
    return this.element.getBoundingClientRect().height || 1;
  }

  onDown(e) {
    if (!this.ready() || this.drag) return;
    let kind = { 0: "orbit", 1: "pan", 2: "zoom" }[e.button];
    if (!kind) return;
    if (kind === "orbit" && e.shiftKey) kind = "pan";
    else if (kind === "orbit" && (e.ctrlKey || e.metaKey)) kind = "zoom";
    e.preventDefault();
    this.element.focus({ preventScroll: true });
    this.element.setPointerCapture(e.pointerId);
    this.drag = { kind, id: e.pointerId, x: e.clientX, y: e.clientY };
    this.options.onInteraction?.(true);
  }

  onMove(e) {
    const d = this.drag;
    if (!d || e.pointerId !== d.id) return;
    const dx = e.clientX - d.x, dy = e.clientY - d.y;
    if (dx === 0 && dy === 0) return;
    d.x = e.clientX;
    d.y = e.clientY;
    this.apply(d.kind, dx, dy);
  }

  onUp(e) {
    const d = this.drag;
    if (!d || e.pointerId !== d.id) return;
    this.drag = null;
    if (this.element.hasPointerCapture?.(e.pointerId)) this.element.releasePointerCapture(e.pointerId);
    this.options.onInteraction?.(false);
  }

  onWheel(e) {
    if (!this.ready()) return;
    e.preventDefault();
    const lines = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaMode === 2 ? e.deltaY * 400 : e.deltaY;
    this.zoomBy(Math.exp(Math.max(-1, Math.min(1, lines * 0.0015))));
  }

  /** Applies a drag of dx, dy pixels. */
  apply(kind, dx, dy) {
    const c = this.options.camera();
    if (!c) return;
    if (kind === "orbit") this.options.move(orbit(c, -dx * ORBIT_RADIANS_PER_PIXEL, -dy * ORBIT_RADIANS_PER_PIXEL), "position");
    else if (kind === "pan") this.options.move(pan(c, dx, dy, this.imageHeight()), "both");
    else if (kind === "zoom") this.zoomBy(Math.exp(dy * 0.005));
  }

  zoomBy(factor) {
    const c = this.options.camera();
    if (!c) return;
    const [lo, hi] = this.options.zoomLimits?.() ?? [0, Infinity];
    this.options.move(zoom(c, factor, lo, hi), "position");
  }

  /** Keyboard: returns true when the key moved the camera. */
  key(e) {
    if (!this.ready()) return false;
    const arrows = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, -1], ArrowDown: [0, 1] };
    if (arrows[e.key]) {
      const [x, y] = arrows[e.key];
      const c = this.options.camera();
      if (e.shiftKey) this.options.move(pan(c, x * KEY_PAN_PIXELS, y * KEY_PAN_PIXELS, this.imageHeight()), "both");
      else this.options.move(orbit(c, -x * KEY_ORBIT, -y * KEY_ORBIT), "position");
      return true;
    }
    if (e.key === "+" || e.key === "=" || e.key === "PageUp") {
      this.zoomBy(1 / KEY_ZOOM);
      return true;
    }
    if (e.key === "-" || e.key === "_" || e.key === "PageDown") {
      this.zoomBy(KEY_ZOOM);
      return true;
    }
    return false;
  }
}
