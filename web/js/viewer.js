// The live image: decodes the newest frame into the canvas. A frame that arrives while one is being
// decoded replaces any waiting one (latest wins, as on the server), so a slow decoder shows fewer
// frames, never older ones.

export class Viewer extends EventTarget {
  constructor(canvas) {
    super();
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d", { alpha: false });
    this.decoding = false;
    this.waiting = null;
    this.current = null;  // the frame on screen: {header, bytes, mime}
    this.shown = 0;
    this.shownTimes = [];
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
      const bitmap = await createImageBitmap(new Blob([frame.bytes], { type: frame.mime }));
      const scale = frame.header.scale ?? 1;
      const w = frame.header.width * scale, h = frame.header.height * scale;
      if (this.canvas.width !== w || this.canvas.height !== h) {
        this.canvas.width = w;
        this.canvas.height = h;
      }
      this.ctx.imageSmoothingEnabled = true;
      this.ctx.drawImage(bitmap, 0, 0, w, h);
      bitmap.close();
      this.current = frame;
      this.shown += 1;
      const now = performance.now();
      this.shownTimes.push(now);
      while (this.shownTimes.length && now - this.shownTimes[0] > 1000) this.shownTimes.shift();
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

  /** Frames drawn over the last second. */
  shownFps() {
    const now = performance.now();
    return this.shownTimes.filter((t) => now - t <= 1000).length;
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
