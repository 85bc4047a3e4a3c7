// Colours of the robots: a perceptual palette by id (hues a golden angle apart at one OKLCH
// lightness and chroma, so neighbours differ and no colour shouts), or colour by ‖eᵢ‖ on the
// viridis scale (perceptually uniform, readable in grey). Colours come in a fixed number of
// buckets so that the scene fills one path per colour however many robots there are.

export const LEADER_COLOR = '#d62728';
export const PALETTE_SIZE = 24;

// OKLCH (L in 0..1, C, h in degrees) to an sRGB hex string (Björn Ottosson's OKLab matrices).
function oklch(L, C, h) {
  const a = C * Math.cos((h * Math.PI) / 180);
  const b = C * Math.sin((h * Math.PI) / 180);
  const l = (L + 0.3963377774 * a + 0.2158037573 * b) ** 3;
  const m = (L - 0.1055613458 * a - 0.0638541728 * b) ** 3;
  const s = (L - 0.0894841775 * a - 1.291485548 * b) ** 3;
  const rgb = [
    4.0767416621 * l - 3.3077115913 * m + 0.2309699292 * s,
    -1.2684380046 * l + 2.6097574011 * m - 0.3413193965 * s,
    -0.0041960863 * l - 0.7034186147 * m + 1.707614701 * s,
  ].map((v) => {
    const c = Math.min(1, Math.max(0, v));
    const g = c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055;
    return Math.round(g * 255).toString(16).padStart(2, '0');
  });
  return `#${rgb.join('')}`;
}

// Follower k (1-based) takes hue 250° + k·137.5°; two lightnesses alternate for more contrast.
export const PALETTE = Array.from({ length: PALETTE_SIZE }, (_, k) => oklch(k % 2 ? 0.52 : 0.66, 0.13, (250 + k * 137.508) % 360));

export function colorById(id) {
  return id === 0 ? LEADER_COLOR : PALETTE[(id - 1) % PALETTE_SIZE];
}

// viridis at 9 stops, interpolated into ERROR_BUCKETS colours.
const VIRIDIS = ['#440154', '#472d7b', '#3b528b', '#2c728e', '#21918c', '#28ae80', '#5ec962', '#addc30', '#fde725'];
export const ERROR_BUCKETS = 16;
const hex = (c) => [1, 3, 5].map((k) => parseInt(c.slice(k, k + 2), 16));
export const ERROR_COLORS = Array.from({ length: ERROR_BUCKETS }, (_, k) => {
  const x = (k / (ERROR_BUCKETS - 1)) * (VIRIDIS.length - 1);
  const i = Math.min(Math.floor(x), VIRIDIS.length - 2);
  const f = x - i;
  const [a, b] = [hex(VIRIDIS[i]), hex(VIRIDIS[i + 1])];
  return `#${a.map((v, j) => Math.round(v + f * (b[j] - v)).toString(16).padStart(2, '0')).join('')}`;
});

// ‖eᵢ‖ on a log scale between lo and hi (errors span decades while a formation converges).
export function errorBucket(e, lo, hi) {
  if (!(e > 0)) return 0;
  const x = (Math.log10(e) - Math.log10(lo)) / (Math.log10(hi) - Math.log10(lo));
  return Math.max(0, Math.min(ERROR_BUCKETS - 1, Math.round(x * (ERROR_BUCKETS - 1))));
}

export function colorByError(e, lo, hi) {
  return ERROR_COLORS[errorBucket(e, lo, hi)];
}
