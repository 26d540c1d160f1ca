// Named colormaps (docs/SCENE.md, "Colormaps"), the same control points as src/core/colormaps.cpp,
// so the colour bars the client draws are the colours the renderer uses. Linear RGB between stops.

export const COLORMAP_NAMES = Object.freeze([
  "red-green", "temperature", "two-hue", "viridis", "inferno",
  "magma", "plasma", "cividis", "cool-warm", "grayscale",
]);

export const COLORMAP_LABELS = Object.freeze({
  "red-green": "Red-Green", "temperature": "Temperature", "two-hue": "Two-Hue", "viridis": "Viridis",
  "inferno": "Inferno", "magma": "Magma", "plasma": "Plasma", "cividis": "Cividis",
  "cool-warm": "Cool-Warm", "grayscale": "Grayscale",
});

// name -> [[x, "#RRGGBB"], ...]
const STOPS = {
  "red-green": [[0, "#FF0000"], [0.5, "#FFFF00"], [1, "#00FF00"]],
  "temperature": [[0, "#000000"], [0.2, "#600000"], [0.4, "#CC1A00"], [0.6, "#FF8000"], [0.8, "#FFE033"], [1, "#FFFFFF"]],
  "two-hue": [[0, "#2166AC"], [0.25, "#92C5DE"], [0.5, "#F7F7F7"], [0.75, "#FDB863"], [1, "#E66101"]],
  "viridis": [[0, "#440154"], [0.062745, "#47186A"], [0.12549, "#472C7B"], [0.188235, "#424085"], [0.25098, "#3A528B"], [0.313725, "#32628D"], [0.376471, "#2C728E"], [0.439216, "#26818E"], [0.501961, "#20908C"], [0.564706, "#1E9F88"], [0.627451, "#28AE7F"], [0.690196, "#3EBC73"], [0.752941, "#5EC961"], [0.815686, "#83D34B"], [0.878431, "#ADDC30"], [0.941176, "#D7E219"], [1, "#FDE724"]],
  "inferno": [[0, "#000003"], [0.062745, "#0A0723"], [0.12549, "#200C4A"], [0.188235, "#3C0965"], [0.25098, "#570F6D"], [0.313725, "#70196E"], [0.376471, "#892269"], [0.439216, "#A32B61"], [0.501961, "#BB3754"], [0.564706, "#D14643"], [0.627451, "#E45A31"], [0.690196, "#F1721D"], [0.752941, "#F98E08"], [0.815686, "#FBAC10"], [0.878431, "#F8CB34"], [0.941176, "#F1E968"], [1, "#FCFEA4"]],
  "magma": [[0, "#000003"], [0.062745, "#0A0722"], [0.12549, "#1C1046"], [0.188235, "#350F6A"], [0.25098, "#50127B"], [0.313725, "#691C80"], [0.376471, "#822581"], [0.439216, "#9C2E7F"], [0.501961, "#B63679"], [0.564706, "#D0416F"], [0.627451, "#E65162"], [0.690196, "#F56A5B"], [0.752941, "#FB8861"], [0.815686, "#FEA671"], [0.878431, "#FEC488"], [0.941176, "#FDE1A3"], [1, "#FBFCBF"]],
  "plasma": [[0, "#0C0786"], [0.062745, "#310496"], [0.12549, "#4C02A1"], [0.188235, "#6500A7"], [0.25098, "#7E03A7"], [0.313725, "#9511A1"], [0.376471, "#A92395"], [0.439216, "#BB3586"], [0.501961, "#CB4777"], [0.564706, "#D95969"], [0.627451, "#E56C5B"], [0.690196, "#F0804D"], [0.752941, "#F89540"], [0.815686, "#FCAC32"], [0.878431, "#FDC427"], [0.941176, "#F8DF24"], [1, "#EFF821"]],
  "cividis": [[0, "#00204C"], [0.062745, "#002B68"], [0.12549, "#06366E"], [0.188235, "#2C416B"], [0.25098, "#414D6B"], [0.313725, "#51586C"], [0.376471, "#60646E"], [0.439216, "#6F6F72"], [0.501961, "#7C7B78"], [0.564706, "#8C8878"], [0.627451, "#9C9477"], [0.690196, "#ACA173"], [0.752941, "#BDAF6E"], [0.815686, "#CEBD67"], [0.878431, "#E0CB5D"], [0.941176, "#F3DB4F"], [1, "#FFE945"]],
  "cool-warm": [[0, "#3B4CC0"], [0.0625, "#4D68D7"], [0.125, "#6282EA"], [0.1875, "#779AF7"], [0.25, "#8DB0FE"], [0.3125, "#A3C2FF"], [0.375, "#B8D0F9"], [0.4375, "#CCD9EE"], [0.5, "#DDDDDD"], [0.5625, "#ECD3C5"], [0.625, "#F5C4AD"], [0.6875, "#F7B194"], [0.75, "#F49A7B"], [0.8125, "#EC7F63"], [0.875, "#DE604D"], [0.9375, "#CB3E38"], [1, "#B40426"]],
  "grayscale": [[0, "#000000"], [1, "#FFFFFF"]],
};

function hexToRgb(hex) {
  const v = parseInt(hex.slice(1), 16);
  return [((v >> 16) & 255) / 255, ((v >> 8) & 255) / 255, (v & 255) / 255];
}

const PARSED = Object.fromEntries(
  Object.entries(STOPS).map(([name, stops]) => [name, stops.map(([x, hex]) => [x, ...hexToRgb(hex)])]));

/** Colour [r, g, b] in [0, 1] of a named colormap at v in [0, 1]; null for an unknown name. */
export function colormapColor(name, v, reverse = false) {
  const stops = PARSED[name];
  if (!stops) return null;
  let x = Math.min(1, Math.max(0, v));
  if (reverse) x = 1 - x;
  if (x <= stops[0][0]) return stops[0].slice(1);
  for (let i = 1; i < stops.length; ++i) {
    const [x1, ...c1] = stops[i];
    if (x <= x1) {
      const [x0, ...c0] = stops[i - 1];
      const t = x1 > x0 ? (x - x0) / (x1 - x0) : 1;
      return [0, 1, 2].map((k) => c0[k] + (c1[k] - c0[k]) * t);
    }
  }
  return stops[stops.length - 1].slice(1);
}

/** Colour of a colour-points list [[x, r, g, b], ...] at v (constant beyond the ends). */
export function pointsColor(points, v, reverse = false) {
  let x = Math.min(1, Math.max(0, v));
  if (reverse) x = 1 - x;
  if (x <= points[0][0]) return points[0].slice(1, 4);
  for (let i = 1; i < points.length; ++i) {
    if (x <= points[i][0]) {
      const p0 = points[i - 1], p1 = points[i];
      const t = p1[0] > p0[0] ? (x - p0[0]) / (p1[0] - p0[0]) : 1;
      return [1, 2, 3].map((k) => p0[k] + (p1[k] - p0[k]) * t);
    }
  }
  return points[points.length - 1].slice(1, 4);
}

export function isColormapName(name) {
  return typeof name === "string" && Object.prototype.hasOwnProperty.call(PARSED, name);
}
