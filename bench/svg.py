"""Line charts as SVG, written by hand (no plotting package on the GPU machine): axes, ticks, linear,
log10 or log2 scales, min-max error bars, a legend, a title and a caption. Used by bench/report.py."""

import math
from xml.sax.saxutils import escape

WIDTH, HEIGHT = 760, 460
LEFT, RIGHT, TOP, BOTTOM = 78, 210, 58, 62
COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"]


def number(v):
    """A tick label: short, no trailing zeros."""
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1e6 or a < 1e-3:
        m, e = ("%.0e" % v).split("e")
        return "%se%d" % (m, int(e))
    if a >= 100:
        return "%.0f" % v
    return ("%.3g" % v)


class Axis:
    def __init__(self, values, scale, ticks=None, categorical=False):
        self.scale = scale  # "linear", "log" (base 10 ticks) or "log2"
        finite = [v for v in values if v is not None and math.isfinite(v) and (scale == "linear" or v > 0)]
        if not finite:
            finite = [1.0]
        lo, hi = min(finite), max(finite)
        if ticks:
            lo, hi = min(lo, min(ticks)), max(hi, max(ticks))
        if categorical:
            lo, hi = lo - 0.5, hi + 0.5
        elif scale == "linear":
            lo = min(lo, 0.0)
            if hi <= lo:
                hi = lo + 1
            hi = hi + 0.05 * (hi - lo)
        else:
            if hi <= lo:
                lo, hi = lo / 2, hi * 2
            lo, hi = lo / 1.25, hi * 1.25
        self.lo, self.hi = lo, hi
        self.ticks = ticks or self.auto_ticks()

    def t(self, v):
        """0..1 along the axis."""
        if self.scale == "linear":
            return (v - self.lo) / (self.hi - self.lo)
        return (math.log(v) - math.log(self.lo)) / (math.log(self.hi) - math.log(self.lo))

    def auto_ticks(self):
        if self.scale == "linear":
            span = self.hi - self.lo
            raw = span / 6
            power = 10 ** math.floor(math.log10(raw))
            step = min((m * power for m in (1, 2, 5, 10) if m * power >= raw), default=power * 10)
            first = math.ceil(self.lo / step) * step
            return [first + i * step for i in range(int((self.hi - first) / step) + 1)]
        if self.scale == "log2":
            return [2.0 ** k for k in range(math.ceil(math.log2(self.lo)), math.floor(math.log2(self.hi)) + 1)]
        decades = range(math.floor(math.log10(self.lo)), math.ceil(math.log10(self.hi)) + 1)
        ticks = [m * 10.0 ** d for d in decades for m in (1, 2, 5)]
        ticks = [v for v in ticks if self.lo <= v <= self.hi]
        if len(ticks) < 3:  # a narrow range: every integer multiple
            ticks = [m * 10.0 ** d for d in decades for m in range(1, 10)]
            ticks = [v for v in ticks if self.lo <= v <= self.hi]
        if len(ticks) > 9:
            ticks = [v for v in ticks if abs(math.log10(v) - round(math.log10(v))) < 1e-9]
        return ticks


def line_chart(path, title, caption, xlabel, ylabel, series, xscale="linear", yscale="linear", xticks=None,
               xlabels=None, ylines=None):
    """series: [{"label", "points": [(x, y, lo, hi)], "dashed": bool, "lines": bool}]; lo/hi may be
    None. xlabels: {x: text} for categorical axes. ylines: [(y, label)] horizontal reference lines."""
    xs = [p[0] for s in series for p in s["points"]]
    ys = [v for s in series for p in s["points"] for v in (p[1], p[2], p[3]) if v is not None]
    ys += [y for y, _ in (ylines or [])]
    x_axis = Axis(xs, xscale, xticks, categorical=bool(xlabels))
    y_axis = Axis(ys, yscale)
    plot_w, plot_h = WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM

    def px(v):
        return LEFT + x_axis.t(v) * plot_w

    def py(v):
        return TOP + (1 - y_axis.t(v)) * plot_h

    def inside(x, y):
        ok_x = x is not None and (xscale == "linear" or x > 0)
        ok_y = y is not None and (yscale == "linear" or y > 0)
        return ok_x and ok_y

    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d" '
           'font-family="DejaVu Sans, Arial, sans-serif" font-size="12">' % (WIDTH, HEIGHT, WIDTH, HEIGHT),
           '<rect width="100%" height="100%" fill="white"/>',
           '<text x="%d" y="22" font-size="15" font-weight="bold">%s</text>' % (LEFT, escape(title))]
    for i, line in enumerate(caption.split("\n")[:2]):
        out.append('<text x="%d" y="%d" font-size="11" fill="#444">%s</text>' % (LEFT, 38 + 13 * i, escape(line)))
    out.append('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="#333"/>' % (LEFT, TOP, plot_w, plot_h))
    for v in x_axis.ticks:
        if not (x_axis.lo <= v <= x_axis.hi):
            continue
        x = px(v)
        out.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#ddd"/>' % (x, TOP, x, TOP + plot_h))
        out.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#333"/>' % (x, TOP + plot_h, x, TOP + plot_h + 5))
        label = (xlabels or {}).get(v, number(v))
        out.append('<text x="%.1f" y="%d" text-anchor="middle">%s</text>' % (x, TOP + plot_h + 18, escape(label)))
    for v in y_axis.ticks:
        if not (y_axis.lo <= v <= y_axis.hi):
            continue
        y = py(v)
        out.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#ddd"/>' % (LEFT, y, LEFT + plot_w, y))
        out.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#333"/>' % (LEFT - 5, y, LEFT, y))
        out.append('<text x="%d" y="%.1f" text-anchor="end">%s</text>' % (LEFT - 8, y + 4, escape(number(v))))
    scale_note = {"linear": "", "log": " (log scale)", "log2": " (log2 scale)"}
    out.append('<text x="%d" y="%d" text-anchor="middle">%s</text>' %
               (LEFT + plot_w / 2, HEIGHT - 18, escape(xlabel + scale_note[xscale])))
    out.append('<text x="16" y="%d" text-anchor="middle" transform="rotate(-90 16 %d)">%s</text>' %
               (TOP + plot_h / 2, TOP + plot_h / 2, escape(ylabel + scale_note[yscale])))
    for y, label in ylines or []:
        if (yscale == "linear" or y > 0) and y_axis.lo <= y <= y_axis.hi:
            out.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#555" stroke-dasharray="2,3"/>' %
                       (LEFT, py(y), LEFT + plot_w, py(y)))
            out.append('<text x="%d" y="%.1f" font-size="10" fill="#555">%s</text>' % (LEFT + 4, py(y) - 3, escape(label)))
    legend_y = TOP + 6
    for i, s in enumerate(series):
        colour = COLOURS[i % len(COLOURS)]
        dash = ' stroke-dasharray="6,4"' if s.get("dashed") else ""
        points = sorted((p for p in s["points"] if inside(p[0], p[1])), key=lambda p: p[0])
        if s.get("lines", True) and len(points) > 1:
            path_data = " ".join("%s%.1f,%.1f" % ("M" if j == 0 else "L", px(p[0]), py(p[1])) for j, p in enumerate(points))
            out.append('<path d="%s" fill="none" stroke="%s" stroke-width="1.8"%s/>' % (path_data, colour, dash))
        for p in points:
            x, y = px(p[0]), py(p[1])
            lo, hi = p[2], p[3]
            if inside(p[0], lo) and inside(p[0], hi) and hi > lo:
                out.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="%s"/>' % (x, py(lo), x, py(hi), colour))
                for v in (lo, hi):
                    out.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="%s"/>' % (x - 4, py(v), x + 4, py(v), colour))
            fill = "white" if s.get("dashed") else colour
            out.append('<circle cx="%.1f" cy="%.1f" r="3.5" fill="%s" stroke="%s" stroke-width="1.5"/>' % (x, y, fill, colour))
        lx = LEFT + plot_w + 14
        out.append('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="%s" stroke-width="1.8"%s/>' %
                   (lx, legend_y, lx + 24, legend_y, colour, dash))
        out.append('<circle cx="%d" cy="%d" r="3.5" fill="%s" stroke="%s" stroke-width="1.5"/>' %
                   (lx + 12, legend_y, "white" if s.get("dashed") else colour, colour))
        for k, part in enumerate(wrap(s["label"], 24)):
            out.append('<text x="%d" y="%d" font-size="11">%s</text>' % (lx + 30, legend_y + 4 + 13 * k, escape(part)))
        legend_y += 14 + 13 * len(wrap(s["label"], 24))
    if any(p[2] is not None for s in series for p in s["points"]):
        out.append('<text x="%d" y="%d" font-size="10" fill="#555">bars: min-max</text>' % (LEFT + plot_w + 14, legend_y + 6))
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def wrap(text, width):
    words, lines, line = text.split(), [], ""
    for w in words:
        if line and len(line) + 1 + len(w) > width:
            lines.append(line)
            line = w
        else:
            line = (line + " " + w).strip()
    return lines + ([line] if line else [])
