// @ts-check
// Live gain plots: one line per lane over the last 100 m walked.

/** The band's fill: the gains users could not tell from 1. */
export const BAND = '#dff0df';

/**
 * Draws column `col` of each series (flat [metres, g_T, g_C, ...]) between `lo` and `hi`;
 * `band` (`{lo, hi, label}`, or null): the perceptual thresholds, shaded, with their name.
 */
export function drawPlot(canvas, series, col, lo, hi, colours, band = null) {
  // A small canvas redrawn every frame: in memory (no GPU round trip per frame; the first
  // call's options fix the context).
  const g = canvas.getContext('2d', { willReadFrequently: true });
  const w = canvas.width, h = canvas.height;
  g.fillStyle = '#fafaf6';
  g.fillRect(0, 0, w, h);
  const y = (v) => h - 4 - ((v - lo) / (hi - lo)) * (h - 8);
  if (band) {
    const top = y(Math.min(band.hi, hi)), bottom = y(Math.max(band.lo, lo));
    g.fillStyle = BAND;
    g.fillRect(0, top, w, bottom - top);
    g.strokeStyle = '#8b8';
    g.setLineDash([4, 3]);
    g.beginPath();
    g.moveTo(0, top); g.lineTo(w, top); g.moveTo(0, bottom); g.lineTo(w, bottom);
    g.stroke();
    g.setLineDash([]);
    g.fillStyle = '#474';
    g.font = '10px sans-serif';
    g.fillText(band.label, w - 6 - g.measureText(band.label).width, top - 2 > 10 ? top - 2 : top + 10);
  }
  g.strokeStyle = '#ccc';
  g.lineWidth = 1;
  g.beginPath();
  const mid = col === 1 ? 1 : 0;
  g.moveTo(0, y(mid)); g.lineTo(w, y(mid));
  g.stroke();
  g.fillStyle = '#888';
  g.font = '10px sans-serif';
  g.fillText(hi.toFixed(2), 2, 10);
  g.fillText(lo.toFixed(2), 2, h - 2);
  series.forEach((a, k) => {
    const n = a.length / 3;
    if (n < 2) return;
    const end = a[(n - 1) * 3];
    const x = (d) => w - ((end - d) / 100) * w;
    g.strokeStyle = colours[k % colours.length];
    g.beginPath();
    // At most one point per pixel column.
    const stride = Math.max(1, Math.floor(n / w));
    for (let i = 0; i < n; i += stride) {
      const px = x(a[i * 3]), py = y(a[i * 3 + col]);
      if (i === 0) g.moveTo(px, py); else g.lineTo(px, py);
    }
    g.stroke();
  });
}
