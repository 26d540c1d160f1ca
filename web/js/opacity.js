// The opacity curve as control points (docs/SCENE.md: {"opacity": {"points": [[x, a], ...]}}), the
// model behind the transfer-function editor's curve: insert, move and delete points so that x stays
// strictly increasing within [0, 1], a within [0, 1], and 2 to MAX_POINTS of them; and turning any
// other opacity (an erf curve, a constant, a preset's points) into such points. Pure functions.

export const MAX_POINTS = 256;
export const MIN_POINTS = 2;
// Neighbours stay this far apart in x: the scene keeps single precision, and a point needs a few
// pixels of its own on the curve to be grabbed.
export const MIN_GAP = 1 / 512;
const DIGITS = 1e4;  // what is sent: 4 decimals (the echo then reads back the same numbers)

const clamp01 = (v) => Math.min(1, Math.max(0, v));
const round = (v) => Math.round(v * DIGITS) / DIGITS;

/** The piecewise-linear value of points [[x, a], ...] (x non-decreasing) at x; constant beyond the ends. */
export function pointsValue(points, x) {
  if (x <= points[0][0]) return points[0][1];
  for (let i = 1; i < points.length; ++i)
    if (x < points[i][0]) {
      const [x0, a0] = points[i - 1], [x1, a1] = points[i];
      return a0 + ((a1 - a0) * (x - x0)) / (x1 - x0);
    }
  return points[points.length - 1][1];
}

/**
 * Where point i may go in x: between its neighbours, MIN_GAP from each, within [0, 1].
 */
function xLimits(points, i) {
  const lo = i > 0 ? points[i - 1][0] + MIN_GAP : 0;
  const hi = i < points.length - 1 ? points[i + 1][0] - MIN_GAP : 1;
  return [lo, hi];
}

/**
 * Inserts a point at (x, a) (clamped to [0, 1]): {points, index} of the new list and the new point,
 * or {points, index: -1} unchanged when there are MAX_POINTS already or no room at x (closer than
 * MIN_GAP to a point: that point is the one to move).
 */
export function insertPoint(points, x, a) {
  x = clamp01(x);
  if (points.length >= MAX_POINTS || points.some((p) => Math.abs(p[0] - x) < MIN_GAP)) return { points, index: -1 };
  const index = points.findIndex((p) => p[0] > x);
  const at = index < 0 ? points.length : index;
  const out = points.map((p) => [...p]);
  out.splice(at, 0, [round(x), round(clamp01(a))]);
  return { points: out, index: at };
}

/** Moves point i towards (x, a): x kept between its neighbours, a in [0, 1]. A new list. */
export function movePoint(points, i, x, a) {
  if (i < 0 || i >= points.length) return points;
  const [lo, hi] = xLimits(points, i);
  const out = points.map((p) => [...p]);
  // Rounded inside the limits (a rounded value just past one would touch the neighbour); a point
  // wedged between two close ones keeps its x.
  const [rlo, rhi] = [Math.ceil(lo * DIGITS) / DIGITS, Math.floor(hi * DIGITS) / DIGITS];
  out[i] = [rlo <= rhi ? Math.min(Math.max(round(x), rlo), rhi) : points[i][0], round(clamp01(a))];
  return out;
}

/** Removes point i, unless only MIN_POINTS are left. A new list (the same one when nothing changed). */
export function removePoint(points, i) {
  if (points.length <= MIN_POINTS || i < 0 || i >= points.length) return points;
  return points.filter((_, k) => k !== i);
}

/** The point nearest to (x, y) in pixels (of a curve drawn by toPixel(point) → [px, py]) within radius, or -1. */
export function pickPoint(points, toPixel, px, py, radius) {
  let best = -1, bestD = radius;
  points.forEach((p, i) => {
    const [qx, qy] = toPixel(p);
    const d = Math.hypot(qx - px, qy - py);
    if (d <= bestD) {
      best = i;
      bestD = d;
    }
  });
  return best;
}

/**
 * Points that follow fn over [0, 1] within `tolerance` (Douglas–Peucker on a sampling MIN_GAP
 * apart), at most maxPoints of them: how an erf curve or a long table becomes a few points to edit.
 */
export function simplify(fn, tolerance = 0.004, maxPoints = 32) {
  const samples = Math.round(1 / MIN_GAP);
  const xs = Array.from({ length: samples + 1 }, (_, i) => i / samples);
  const ys = xs.map((x) => clamp01(fn(x)));
  const keep = new Set([0, samples]);
  // Repeatedly adds the sample farthest from the polyline of the points kept so far.
  while (keep.size < maxPoints) {
    const kept = [...keep].sort((a, b) => a - b);
    let worst = -1, worstErr = tolerance;
    for (let k = 1; k < kept.length; ++k) {
      const i0 = kept[k - 1], i1 = kept[k];
      for (let i = i0 + 1; i < i1; ++i) {
        const t = (xs[i] - xs[i0]) / (xs[i1] - xs[i0]);
        const err = Math.abs(ys[i0] + (ys[i1] - ys[i0]) * t - ys[i]);
        if (err > worstErr) {
          worst = i;
          worstErr = err;
        }
      }
    }
    if (worst < 0) break;
    keep.add(worst);
  }
  return [...keep].sort((a, b) => a - b).map((i) => [round(xs[i]), round(ys[i])]);
}

/**
 * Points of any opacity the scene may hold (x non-decreasing, possibly beyond [0, 1], steps, up to
 * 4096 of them) made editable: within [0, 1] with the curve's values at the ends, x strictly
 * increasing and at least MIN_GAP apart, at most MAX_POINTS. A list that is already so is kept
 * (rounded); others are resampled (a step becomes a rise over MIN_GAP).
 */
export function editablePoints(points) {
  if (!Array.isArray(points) || points.length === 0) return [[0, 0], [1, 1]];
  const curve = (x) => clamp01(pointsValue(points, x));
  const inside = points.filter((p) => p[0] > 0 && p[0] < 1).map((p) => [p[0], clamp01(p[1])]);
  const list = [[0, curve(0)], ...inside, [1, curve(1)]].map(([x, a]) => [round(x), round(a)]);
  const spaced = list.every((p, i) => i === 0 || p[0] - list[i - 1][0] >= MIN_GAP - 1e-4);
  return spaced && list.length <= MAX_POINTS ? list : simplify(curve, 0.002, MAX_POINTS);
}

/** Whether a list is one the editor may send: 2–256 points, x strictly increasing in [0, 1], a in [0, 1]. */
export function validPoints(points) {
  return Array.isArray(points) && points.length >= MIN_POINTS && points.length <= MAX_POINTS &&
    points.every((p, i) => Array.isArray(p) && p.length === 2 && p.every((v) => Number.isFinite(v) && v >= 0 && v <= 1) &&
      (i === 0 || p[0] > points[i - 1][0]));
}

/** The transfer function's "opacity" for points: {"points": [[x, a], ...]}; throws for a list the scene would refuse. */
export function opacityDocument(points) {
  if (!validPoints(points)) throw new Error("opacity points: 2 to 256 points [x, a] in [0, 1], x strictly increasing");
  return { points: points.map((p) => [p[0], p[1]]) };
}
