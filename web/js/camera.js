// The client's local camera model (thesis §6: orbit around the focal point), in world coordinates.
// Pure functions over {position, focus, up, fov_y_deg}; the SceneState the server relays is the truth,
// these only compute the next camera to ask for.

export const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
export const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const length = (a) => Math.hypot(a[0], a[1], a[2]);
export const normalize = (a) => {
  const l = length(a);
  return l > 0 ? scale(a, 1 / l) : [0, 0, 0];
};

/** Rotates v around the unit axis k by angle (Rodrigues). */
export function rotate(v, k, angle) {
  const c = Math.cos(angle), s = Math.sin(angle);
  return add(add(scale(v, c), scale(cross(k, v), s)), scale(k, dot(k, v) * (1 - c)));
}

export const DEFAULT_CAMERA = Object.freeze({ position: [0, 0, 1], focus: [0, 0, 0], up: [0, 1, 0], fov_y_deg: 45 });

export function copyCamera(c) {
  return { position: [...c.position], focus: [...c.focus], up: [...c.up], fov_y_deg: c.fov_y_deg ?? 45 };
}

/** Camera frame: forward, right and true up unit vectors. */
export function frame(c) {
  const forward = normalize(sub(c.focus, c.position));
  let right = normalize(cross(forward, c.up));
  if (length(right) === 0) right = normalize(cross(forward, Math.abs(forward[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0]));
  return { forward, right, up: cross(right, forward) };
}

const MIN_POLAR = (3 * Math.PI) / 180;  // keep the view direction this far from the up axis

/**
 * Orbits the position around the focus: yaw about the camera's up axis, pitch about its right axis,
 * by angles in radians. Pitch stops short of the up axis so the view stays defined (SCENE.md).
 */
export function orbit(c, yaw, pitch) {
  const up = normalize(c.up);
  let offset = sub(c.position, c.focus);
  offset = rotate(offset, up, yaw);
  const polar = Math.acos(Math.max(-1, Math.min(1, dot(normalize(offset), up))));
  const limited = Math.max(MIN_POLAR, Math.min(Math.PI - MIN_POLAR, polar - pitch));
  const right = normalize(cross(offset, up));
  if (length(right) > 0) offset = rotate(offset, right, polar - limited);
  return { ...copyCamera(c), position: add(c.focus, offset) };
}

/** Moves position and focus together by dx, dy pixels of an image `height` pixels high. */
export function pan(c, dx, dy, height) {
  const f = frame(c);
  const distance = length(sub(c.focus, c.position));
  const perPixel = (2 * distance * Math.tan(((c.fov_y_deg ?? 45) * Math.PI) / 360)) / Math.max(1, height);
  const move = add(scale(f.right, -dx * perPixel), scale(f.up, dy * perPixel));
  return { ...copyCamera(c), position: add(c.position, move), focus: add(c.focus, move) };
}

/** Scales the distance to the focus by `factor` (< 1 moves closer), within [minDistance, maxDistance]. */
export function zoom(c, factor, minDistance = 0, maxDistance = Infinity) {
  const offset = sub(c.position, c.focus);
  const distance = length(offset);
  if (!(distance > 0)) return copyCamera(c);
  const lo = Math.max(minDistance, distance * 1e-6);
  const target = Math.min(maxDistance, Math.max(lo, distance * factor));
  return { ...copyCamera(c), position: add(c.focus, scale(offset, target / distance)) };
}

/**
 * The renderer's default view of a box (src/render/camera_default.cpp): oblique from above, the
 * longest axis across the image, the box's corners filling 90 % of the half image.
 * area = [min_x, min_y, min_z, max_x, max_y, max_z].
 */
export function defaultCamera(area, width, height, fovYDeg = 45) {
  const lo = area.slice(0, 3), hi = area.slice(3, 6);
  const size = sub(hi, lo);
  const longest = size[0] >= size[1] && size[0] >= size[2] ? 0 : size[1] >= size[2] ? 1 : 2;
  const upAxis = longest === 1 ? 2 : 1;
  const side = 3 - longest - upAxis;
  const up = [0, 0, 0], direction = [0, 0, 0];
  up[upAxis] = 1;
  direction[side] = 0.8;
  direction[upAxis] = 0.55;
  direction[longest] = 0.35;
  return framingCamera(lo, hi, normalize(direction), up, width, height, 0.9, fovYDeg);
}

/**
 * A view straight along one axis of the box, from its + or - side ("+x": the camera on the +x side
 * looking towards -x), framed like the default view. Views along y (the laser's axis) keep z up,
 * the others y.
 */
export function axisCamera(area, axis, sign, width, height, fovYDeg = 45) {
  const lo = area.slice(0, 3), hi = area.slice(3, 6);
  const direction = [0, 0, 0], up = [0, 0, 0];
  direction[axis] = sign;
  up[axis === 1 ? 2 : 1] = 1;
  return framingCamera(lo, hi, direction, up, width, height, 0.9, fovYDeg);
}

function framingCamera(lo, hi, direction, up, width, height, fill, fovYDeg) {
  const centre = scale(add(lo, hi), 0.5);
  const aspect = width / height;
  const tanHalf = Math.tan((fovYDeg * Math.PI) / 360);
  const reachAt = (distance) => {
    const cam = { position: add(centre, scale(direction, distance)), focus: centre, up };
    const f = frame(cam);
    let reach = 0;
    for (let i = 0; i < 8; ++i) {
      const corner = [i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]];
      const d = sub(corner, cam.position);
      const depth = dot(d, f.forward);
      if (depth <= 0) return Infinity;
      reach = Math.max(reach, Math.abs(dot(d, f.right)) / (depth * tanHalf * aspect), Math.abs(dot(d, f.up)) / (depth * tanHalf));
    }
    return reach;
  };
  const diagonal = length(sub(hi, lo)) || 1;
  let near = 1e-3 * diagonal, far = 1e3 * diagonal;
  for (let i = 0; i < 60; ++i) {
    const middle = Math.sqrt(near * far);
    if (reachAt(middle) > fill) near = middle;
    else far = middle;
  }
  return { position: add(centre, scale(direction, far)), focus: centre, up, fov_y_deg: fovYDeg };
}
