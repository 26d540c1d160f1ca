// The live image: decodes the newest frame into the canvas. A frame that arrives while one is being
// decoded replaces any waiting one (latest wins, as on the server), so a slow decoder shows fewer
// frames, never older ones.
//
// Two counts: frames drawn into the canvas, and frames shown — animation frames (the display's
// refresh) that found a new frame drawn since the last one; two frames drawn within one refresh show
// as one. The decode (createImageBitmap) and draw (drawImage) times and the encoded bytes of every frame are summed, so a
// reader can take means over any span from two readings.

export class Viewer extends EventTarget {
  constructor(canvas) {
    super();
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d", { alpha: false });
    this.decoding = false;
    this.waiting = null;
    this.current = null;  // the frame on screen: {header, bytes, mime}
    this.drawn = 0;
    this.shown = 0;
    this.shownTimes = [];
    this.drawnTimes = [];  // [time, decode + draw ms] of the last second's frames
    this.decodeMs = 0;     // sums over all frames drawn
    this.drawMs = 0;
    this.bytes = 0;        // encoded bytes of the frames drawn
    this.presentPending = false;
  }

  show(frame) {
    if (this.decoding) {
      this.waiting = frame;
      return;
    }
    this.decode(frame);
  }

  async decode(frame) {
    this.decoding = true;
    try {
      const t0 = performance.now();
      const bitmap = await createImageBitmap(new Blob([frame.bytes], { type: frame.mime }));
      const t1 = performance.now();
      const scale = frame.header.scale ?? 1;
      const w = frame.header.width * scale, h = frame.header.height * scale;
      if (this.canvas.width !== w || this.canvas.height !== h) {
        this.canvas.width = w;
        this.canvas.height = h;
      }
      this.ctx.imageSmoothingEnabled = true;
      this.ctx.drawImage(bitmap, 0, 0, w, h);
      bitmap.close();
      const now = performance.now();
      this.current = frame;
      this.drawn += 1;
      this.decodeMs += t1 - t0;
      this.drawMs += now - t1;
      this.bytes += frame.bytes.byteLength;
      this.drawnTimes.push([now, now - t0]);
      while (this.drawnTimes.length && now - this.drawnTimes[0][0] > 1000) this.drawnTimes.shift();
      this.schedulePresent();
      this.dispatchEvent(new CustomEvent("shown", { detail: frame }));
    } catch (e) {
      console.warn("iris: cannot decode a frame:", e);
    } finally {
      this.decoding = false;
    }
    if (this.waiting) {
      const next = this.waiting;
      this.waiting = null;
      this.decode(next);
    }
  }

  schedulePresent() {
    if (this.presentPending) return;
    this.presentPending = true;
    requestAnimationFrame(() => {
      this.presentPending = false;
      this.shown += 1;
      const now = performance.now();
      this.shownTimes.push(now);
      while (this.shownTimes.length && now - this.shownTimes[0] > 1000) this.shownTimes.shift();
      this.dispatchEvent(new Event("presented"));
    });
  }

  /** Frames shown over the last second. */
  shownFps() {
    const now = performance.now();
    return this.shownTimes.filter((t) => now - t <= 1000).length;
  }

  /** Mean decode + draw ms of the frames drawn over the last second, or null. */
  recentDrawMs() {
    const now = performance.now();
    const recent = this.drawnTimes.filter(([t]) => now - t <= 1000);
    return recent.length ? recent.reduce((sum, [, ms]) => sum + ms, 0) / recent.length : null;
  }

  clear() {
    this.waiting = null;
    this.current = null;
    this.ctx.fillStyle = "#000";
    this.ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
  }
}

/** Offers bytes as a file download. */
export function download(bytes, mime, filename) {
  const url = URL.createObjectURL(new Blob([bytes], { type: mime }));
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}
