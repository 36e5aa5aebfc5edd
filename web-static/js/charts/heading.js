// The heading-over-time chart of a recording (uPlot, canvas): the unwrapped heading (up = left
// = counter-clockwise), ambulation segments shaded, turn events in one lane per level (90°,
// 180°, 270°, 360°) coloured and pointed by direction, and a marker on the trace where each
// turn was counted. Zoom by dragging across the plot, with the buttons, or double-click to see
// everything; the series is re-decimated for the visible range on every zoom (decimate.js), so
// hours-long recordings stay responsive.

import uPlot from '../../vendor/uplot/uPlot.esm.js';
import { palette } from '../colors.js';
import { fmtClock } from '../format.js';
import { decimateMinMax } from './decimate.js';

/** Chart height, CSS px. */
export const CHART_HEIGHT_PX = 400;
/** Fraction of the plot's height given to the event lanes at the bottom. */
const LANE_FRACTION = 0.3;
/** Turn markers on the trace are drawn only when at most this many are visible (else lanes only). */
const MAX_TRACE_MARKERS = 1500;
/** Shortest span the buttons zoom to, s. */
const MIN_SPAN_S = 2;

/**
 * Draws the chart into `container`. `heading`: {t0_s, rate_hz, deg[]}; `turns`: the report's
 * turn events; `segments`: [{start_s, end_s}]; `levels`: Set of levels to show; `onRange(min,
 * max)` is called after each zoom has been drawn.
 * Returns {setLevels(Set), zoom(min, max), reset(), destroy(), uplot}.
 */
export function headingChart(container, { heading, turns, segments, levels, onRange }) {
  const pal = palette();
  const values = heading.deg;
  const n = values.length;
  const rate = heading.rate_hz;
  const t0 = heading.t0_s;
  const tEnd = n > 1 ? t0 + (n - 1) / rate : t0 + 1;
  const LEVELS = [90, 180, 270, 360];
  let shown = new Set(levels || LEVELS);
  let visible = { ymin: -10, ymax: 10 };
  const dpr = () => window.devicePixelRatio || 1;

  const width = () => Math.max(320, container.clientWidth - 4);

  // A text alternative for screen readers: what the chart shows, in numbers.
  const lefts = turns.filter((t) => t.direction === 'left').length;
  const walkingS = segments.reduce((acc, g) => acc + Math.max(0, g.end_s - g.start_s), 0);
  container.setAttribute('role', 'img');
  container.setAttribute('aria-label',
    `Heading over ${Math.round(tEnd - t0)} s (positive = left, counter-clockwise): ${turns.length} turn events, ` +
    `${lefts} left and ${turns.length - lefts} right, and ${segments.length} walking segment${segments.length === 1 ? '' : 's'} ` +
    `of ${Math.round(walkingS)} s in all. The turn events are listed in the table below.`);

  /** Heading at time t (nearest stored sample), for markers on the trace. */
  const headingAt = (t) => {
    const i = Math.round((t - t0) * rate);
    const v = values[Math.max(0, Math.min(n - 1, i))];
    return Number.isFinite(v) ? v : null;
  };

  function yRange() {
    let { ymin: lo, ymax: hi } = visible;
    if (!Number.isFinite(lo) || !Number.isFinite(hi)) {
      lo = -10;
      hi = 10;
    }
    const span = Math.max(hi - lo, 20);
    const mid = (hi + lo) / 2;
    lo = mid - span / 2;
    hi = mid + span / 2;
    const top = hi + span * 0.06;
    const dataFrac = 1 - LANE_FRACTION;
    const bottomOfData = lo - span * 0.04;
    const min = top - (top - bottomOfData) / dataFrac;
    return [min, top];
  }

  /** y value where the lanes begin (everything below is lane area). */
  function laneTopValue(u) {
    const [min, max] = [u.scales.y.min, u.scales.y.max];
    return min + (max - min) * LANE_FRACTION;
  }

  // The uPlot instance (null while it is being constructed).
  let u = null;

  function decimated(min, max) {
    // One min/max pair per pixel column of the plot area (the container until it is laid out).
    const cols = u && u.bbox.width > 0 ? Math.ceil(u.bbox.width / dpr()) : width();
    const d = decimateMinMax(t0, rate, values, min, max, cols);
    if (Number.isFinite(d.ymin)) visible = { ymin: d.ymin, ymax: d.ymax };
    return [d.x, d.y];
  }

  const shade = (u) => {
    const { ctx } = u;
    const { left, top, width: w, height } = u.bbox;
    const laneTop = u.valToPos(laneTopValue(u), 'y', true);
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, w, height);
    ctx.clip();
    // Ambulation segments: shaded behind the trace, above the lanes.
    ctx.fillStyle = pal.walk;
    for (const s of segments) {
      const x0 = u.valToPos(s.start_s, 'x', true);
      const x1 = u.valToPos(s.end_s, 'x', true);
      if (x1 < left || x0 > left + w) continue;
      ctx.fillRect(x0, top, Math.max(1, x1 - x0), laneTop - top);
    }
    ctx.restore();
  };

  const lanes = (u) => {
    const { ctx } = u;
    const { left, top, width: w, height } = u.bbox;
    const laneTop = u.valToPos(laneTopValue(u), 'y', true);
    const laneH = (top + height - laneTop) / LEVELS.length;
    const px = dpr();
    ctx.save();
    // Lane background covers grid lines.
    ctx.fillStyle = '#f5f7f9';
    ctx.fillRect(left, laneTop, w, top + height - laneTop);
    ctx.strokeStyle = pal.line;
    ctx.lineWidth = px;
    ctx.beginPath();
    for (let i = 0; i <= LEVELS.length; i++) {
      const y = Math.round(laneTop + i * laneH) + 0.5;
      ctx.moveTo(left, y);
      ctx.lineTo(left + w, y);
    }
    ctx.stroke();
    ctx.beginPath();
    ctx.rect(left, laneTop, w, top + height - laneTop);
    ctx.clip();
    const xmin = u.scales.x.min;
    const xmax = u.scales.x.max;
    const inView = turns.filter((t) => t.end_s >= xmin && t.start_s <= xmax);
    for (const t of inView) {
      const li = LEVELS.indexOf(t.level_deg);
      if (li < 0) continue;
      const dim = !shown.has(t.level_deg);
      const yc = laneTop + (li + 0.5) * laneH;
      const x0 = u.valToPos(t.start_s, 'x', true);
      const x1 = u.valToPos(t.end_s, 'x', true);
      ctx.globalAlpha = dim ? 0.18 : 0.55;
      ctx.fillStyle = t.direction === 'left' ? pal.left : pal.right;
      ctx.fillRect(x0, yc - laneH * 0.28, Math.max(px, x1 - x0), laneH * 0.56);
      ctx.globalAlpha = dim ? 0.25 : 1;
      triangle(ctx, x1, yc, Math.min(laneH * 0.38, 7 * px), t.direction);
    }
    ctx.globalAlpha = 1;
    // Lane labels.
    ctx.fillStyle = pal.fg;
    ctx.font = `${11 * px}px system-ui, sans-serif`;
    ctx.textBaseline = 'middle';
    ctx.textAlign = 'left'; // uPlot leaves the axes' alignment on the context
    LEVELS.forEach((lvl, i) => {
      const y = laneTop + (i + 0.5) * laneH;
      const label = `${lvl}°`;
      const tw = ctx.measureText(label).width;
      ctx.fillStyle = 'rgba(245,247,249,0.9)';
      ctx.fillRect(left + 2 * px, y - 7 * px, tw + 6 * px, 14 * px);
      ctx.fillStyle = shown.has(lvl) ? pal.fg : pal.muted;
      ctx.fillText(label, left + 5 * px, y);
    });
    ctx.restore();

    // Markers on the trace where each (shown) turn was counted.
    const marks = inView.filter((t) => shown.has(t.level_deg));
    if (marks.length <= MAX_TRACE_MARKERS) {
      ctx.save();
      ctx.beginPath();
      ctx.rect(left, top, w, laneTop - top);
      ctx.clip();
      for (const t of marks) {
        const v = headingAt(t.end_s);
        if (v === null) continue;
        const x = u.valToPos(t.end_s, 'x', true);
        const y = u.valToPos(v, 'y', true);
        const size = (5 + LEVELS.indexOf(t.level_deg) * 1.5) * px;
        ctx.fillStyle = t.direction === 'left' ? pal.left : pal.right;
        ctx.strokeStyle = '#fff';
        ctx.lineWidth = px;
        triangle(ctx, x, y, size, t.direction, true);
      }
      ctx.restore();
    }
  };

  // Re-decimation after a zoom. uPlot computes which data indices are visible only when the x
  // scale is set, so after swapping the data the same x range is set again; `applied` marks that
  // echo so the setScale hook does not start another round.
  let pending = 0;
  let applied = null;
  const redecimate = () => {
    if (pending) return;
    pending = requestAnimationFrame(() => {
      pending = 0;
      const { min, max } = u.scales.x;
      applied = { min, max };
      u.batch(() => {
        u.setData(decimated(min, max), false);
        u.setScale('x', { min, max });
        const [ymin, ymax] = yRange();
        u.setScale('y', { min: ymin, max: ymax });
      });
      if (onRange) onRange(min, max);
    });
  };
  const onSetScale = (uu, key) => {
    if (key !== 'x') return;
    if (applied && uu.scales.x.min === applied.min && uu.scales.x.max === applied.max) return;
    redecimate();
  };

  const opts = {
    width: width(),
    height: CHART_HEIGHT_PX,
    scales: {
      x: { time: false },
      y: { auto: true, range: () => yRange() },
    },
    axes: [
      {
        label: 'time from the recording start (h:mm:ss)',
        space: 80,
        values: (u, splits) => {
          const span = u.scales.x.max - u.scales.x.min;
          return splits.map((v) => fmtClock(v, span < 20));
        },
        stroke: pal.fg,
        grid: { stroke: '#e6e9ed', width: 1 },
      },
      {
        label: 'heading, °  (↑ left turn · ↓ right turn)',
        stroke: pal.fg,
        size: 60,
        grid: { stroke: '#e6e9ed', width: 1 },
        filter: (u, splits) => {
          const cut = laneTopValue(u);
          return splits.map((v) => (v < cut ? null : v));
        },
        values: (u, splits) => splits.map((v) => (v === null ? '' : `${Math.round(v)}°`)),
      },
    ],
    series: [
      { label: 'time', value: (u, v) => (v === null ? '—' : fmtClock(v, true)) },
      { label: 'heading', stroke: pal.fg, width: 1.25, value: (u, v) => (v === null ? '—' : `${v.toFixed(1)}°`) },
    ],
    cursor: {
      drag: { x: true, y: false, setScale: true },
      bind: { dblclick: () => null },
    },
    legend: { show: true },
    hooks: {
      drawClear: [shade],
      draw: [lanes],
      setScale: [(uu, key) => onSetScale(uu, key)],
    },
  };

  u = new uPlot(opts, decimated(t0, tEnd), container);
  u.setScale('x', { min: t0, max: tEnd });

  // Shows [min, max] with its width kept (at least MIN_SPAN_S, at most the whole recording): a
  // range reaching past either end is shifted back inside [t0, tEnd], so panning at an edge
  // stops there instead of shrinking the window.
  const zoom = (min, max) => {
    const span = Math.min(tEnd - t0, Math.max(MIN_SPAN_S, Math.abs(max - min)));
    const centre = (min + max) / 2;
    const lo = Math.max(t0, Math.min(tEnd - span, centre - span / 2));
    u.setScale('x', { min: lo, max: lo + span });
  };
  const reset = () => u.setScale('x', { min: t0, max: tEnd });
  u.over.addEventListener('dblclick', reset);

  const onResize = () => {
    u.setSize({ width: width(), height: CHART_HEIGHT_PX });
    redecimate();
  };
  window.addEventListener('resize', onResize);

  return {
    uplot: u,
    zoom,
    reset,
    /** Current x range, s. */
    range: () => [u.scales.x.min, u.scales.x.max],
    /** Number of points drawn now (after decimation). */
    drawnPoints: () => u.data[0].length,
    setLevels(set) {
      shown = new Set(set);
      u.redraw(false);
    },
    destroy() {
      window.removeEventListener('resize', onResize);
      if (pending) cancelAnimationFrame(pending);
      u.destroy();
    },
  };
}

/** A triangle at (x, y) pointing left (a left turn) or right (a right turn). */
function triangle(ctx, x, y, size, direction, outline = false) {
  const d = direction === 'left' ? -1 : 1;
  ctx.beginPath();
  ctx.moveTo(x + d * size, y);
  ctx.lineTo(x - d * size * 0.6, y - size * 0.8);
  ctx.lineTo(x - d * size * 0.6, y + size * 0.8);
  ctx.closePath();
  if (outline) ctx.stroke();
  ctx.fill();
}
