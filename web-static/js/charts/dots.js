// Laterality dot plots (SVG): a horizontal LI axis from −1 (all left turns) on the LEFT to +1
// (all right turns) on the RIGHT, so left is left on screen too. The left half is tinted in the
// left colour, the right half in the right colour; participants are neutral dots (colour is
// reserved for direction), each cohort's mean LI a vertical bar with its 95 % CI as a whisker.

import { h } from '../dom.js';
import { palette } from '../colors.js';
import { fmtLI } from '../format.js';

const W = 800;
const PAD_L = 150;
const PAD_R = 24;
const ROW_H = 64;
const AXIS_H = 44;

/** x position of an LI value. */
const xOf = (li) => PAD_L + ((li + 1) / 2) * (W - PAD_L - PAD_R);

/** Marker shapes per group, so two cohorts are told apart without colour. */
const SHAPES = ['circle', 'square'];

/**
 * rows: [{label, level?, groups: [{name, points: [{li, label, href?}], mean, ci: {lower, upper}|null}]}]
 * Returns an <svg>. Each dot has a <title> "code: LI" (hover/tap) and data attributes for tests
 * (code, li, level); the line at LI = 0 has the class `zero`.
 */
export function dotPlot(rows, { title = 'Laterality index per participant' } = {}) {
  const pal = palette();
  const groupsPerRow = Math.max(1, ...rows.map((r) => r.groups.length));
  const rowH = ROW_H * (groupsPerRow > 1 ? 1.35 : 1);
  const H = AXIS_H + rows.length * rowH + 8;
  const plotTop = 6;
  const plotBottom = H - AXIS_H;
  const svg = h('svg', { class: 'dotplot', viewBox: `0 0 ${W} ${H}`, role: 'img', 'aria-label': title });
  svg.appendChild(h('title', {}, title));
  // Tinted halves.
  svg.appendChild(h('rect', { x: xOf(-1), y: plotTop, width: xOf(0) - xOf(-1), height: plotBottom - plotTop, fill: pal.leftTint }));
  svg.appendChild(h('rect', { x: xOf(0), y: plotTop, width: xOf(1) - xOf(0), height: plotBottom - plotTop, fill: pal.rightTint }));
  // Grid and axis.
  for (const v of [-1, -0.5, 0, 0.5, 1]) {
    svg.appendChild(h('line', { class: v === 0 ? 'zero' : null, x1: xOf(v), x2: xOf(v), y1: plotTop, y2: plotBottom, stroke: v === 0 ? pal.fg : '#c4cbd3', 'stroke-width': v === 0 ? 1.5 : 1, 'stroke-dasharray': v === 0 ? null : '3 3' }));
    svg.appendChild(h('text', { x: xOf(v), y: plotBottom + 15, 'text-anchor': 'middle', 'font-size': 12, fill: pal.fg }, v === 0 ? '0' : v > 0 ? `+${v}` : `${v}`));
  }
  svg.appendChild(h('text', { x: xOf(-1), y: plotBottom + 34, 'font-size': 13, 'font-weight': 700, fill: pal.left }, '◀ more LEFT turns (LI < 0)'));
  svg.appendChild(h('text', { x: xOf(1), y: plotBottom + 34, 'text-anchor': 'end', 'font-size': 13, 'font-weight': 700, fill: pal.right }, 'more RIGHT turns (LI > 0) ▶'));
  svg.appendChild(h('text', { x: xOf(0), y: plotBottom + 34, 'text-anchor': 'middle', 'font-size': 12, fill: pal.muted }, 'LI = (R − L)/(R + L)'));

  rows.forEach((row, ri) => {
    const y0 = plotTop + ri * rowH;
    if (ri > 0) svg.appendChild(h('line', { x1: 0, x2: W, y1: y0, y2: y0, stroke: '#c4cbd3' }));
    svg.appendChild(h('text', { x: 8, y: y0 + rowH / 2 + 5, 'font-size': 14, 'font-weight': 700, fill: pal.fg }, row.label));
    if (!row.groups.some((g) => g.points.some((p) => Number.isFinite(p.li)))) {
      svg.appendChild(h('g', { class: 'empty-row' },
        h('rect', { x: xOf(0) - 150, y: y0 + rowH / 2 - 10, width: 300, height: 20, rx: 3, fill: '#ffffff' }),
        h('text', { x: xOf(0), y: y0 + rowH / 2 + 5, 'text-anchor': 'middle', 'font-size': 13, fill: pal.muted },
          'no participant has a turn at this level')));
    }
    const gH = rowH / row.groups.length;
    row.groups.forEach((g, gi) => {
      const yc = y0 + gH * (gi + 0.5);
      const shape = SHAPES[gi % SHAPES.length];
      if (row.groups.length > 1) {
        svg.appendChild(h('text', { x: 8, y: yc + (gi === 0 ? -4 : 14), 'font-size': 11, fill: pal.muted }, `${shapeGlyph(shape)} ${shorten(g.name, 22)}`));
      }
      // CI whisker and mean.
      if (g.ci && Number.isFinite(g.ci.lower) && Number.isFinite(g.ci.upper)) {
        // An interval reaching past ±1 (small n) ends in an arrow instead of a cap, so the
        // axis end is not mistaken for the interval's end.
        const lo = xOf(clamp(g.ci.lower));
        const hi = xOf(clamp(g.ci.upper));
        const yw = yc + 12;
        const end = (x, clipped, dir) => (clipped
          ? h('path', { d: `M${x},${yw} l${-dir * 7},-5 l0,10 z`, fill: pal.fg })
          : h('line', { x1: x, x2: x, y1: yw - 5, y2: yw + 5, stroke: pal.fg, 'stroke-width': 2 }));
        svg.appendChild(h('g', { class: 'ci', dataset: { lower: g.ci.lower, upper: g.ci.upper } },
          h('title', {}, `${g.name}: 95 % CI of the mean ${fmtLI(g.ci.lower)} … ${fmtLI(g.ci.upper)}`),
          h('line', { x1: lo, x2: hi, y1: yw, y2: yw, stroke: pal.fg, 'stroke-width': 2 }),
          end(lo, g.ci.lower < -1, -1),
          end(hi, g.ci.upper > 1, 1)));
      }
      if (Number.isFinite(g.mean)) {
        const xm = xOf(clamp(g.mean));
        svg.appendChild(h('g', { class: 'mean', dataset: { mean: g.mean } },
          h('title', {}, `${g.name}: mean LI ${fmtLI(g.mean)}`),
          h('line', { x1: xm, x2: xm, y1: yc - 16, y2: yc + 17, stroke: pal.fg, 'stroke-width': 3 })));
      }
      // Dots, spread vertically where they would overlap.
      const placed = [];
      for (const p of g.points) {
        if (!Number.isFinite(p.li)) continue;
        const x = xOf(clamp(p.li));
        let k = 0;
        while (placed.some((q) => Math.abs(q.x - x) < 9 && q.k === k) && k < 6) k += 1;
        placed.push({ x, k });
        const dy = (k % 2 === 0 ? -1 : 1) * Math.ceil(k / 2) * 7;
        const node = marker(shape, x, yc - 2 + dy, 5.5, '#2b333d');
        const dot = h('g', { class: 'dot', dataset: { code: p.label, li: p.li, level: row.level } }, h('title', {}, `${p.label}: LI ${fmtLI(p.li)}`), node);
        svg.appendChild(p.href ? svgLink(p.href, dot) : dot);
      }
    });
  });
  return svg;
}

/** An SVG <a> (h('a') would make an HTML anchor, which SVG does not render). */
function svgLink(href, child) {
  const a = document.createElementNS('http://www.w3.org/2000/svg', 'a');
  a.setAttribute('href', href);
  a.appendChild(child);
  return a;
}

/** A name cut to `n` characters with an ellipsis (row labels have ~150 px). */
function shorten(name, n) {
  return name.length > n ? `${name.slice(0, n - 1)}…` : name;
}

function clamp(v) {
  return Math.max(-1, Math.min(1, v));
}

function shapeGlyph(shape) {
  return shape === 'square' ? '■' : '●';
}

function marker(shape, x, y, r, fill) {
  if (shape === 'square') {
    return h('rect', { x: x - r * 0.9, y: y - r * 0.9, width: r * 1.8, height: r * 1.8, fill, stroke: '#fff', 'stroke-width': 1.2 });
  }
  return h('circle', { cx: x, cy: y, r, fill, 'fill-opacity': 0.85, stroke: '#fff', 'stroke-width': 1.2 });
}

/**
 * LI over days (participant view): x = day, y = LI from −1 (bottom, all left) to +1 (top, all
 * right), halves tinted. points: [{day: 'YYYY-MM-DD', li, left, right}].
 */
export function liPerDayPlot(points, { level }) {
  const pal = palette();
  const Wd = 800;
  const Hd = 260;
  const L = 70;
  const R = 20;
  const T = 12;
  const B = 44;
  const svg = h('svg', { class: 'dotplot', id: 'li-per-day', viewBox: `0 0 ${Wd} ${Hd}`, role: 'img', 'aria-label': `Laterality index per day at ${level}°` });
  const yOf = (li) => T + ((1 - li) / 2) * (Hd - T - B);
  const n = points.length;
  const xOfI = (i) => (n <= 1 ? (L + Wd - R) / 2 : L + (i / (n - 1)) * (Wd - L - R));
  svg.appendChild(h('rect', { x: L, y: yOf(1), width: Wd - L - R, height: yOf(0) - yOf(1), fill: pal.rightTint }));
  svg.appendChild(h('rect', { x: L, y: yOf(0), width: Wd - L - R, height: yOf(-1) - yOf(0), fill: pal.leftTint }));
  for (const v of [-1, -0.5, 0, 0.5, 1]) {
    svg.appendChild(h('line', { class: v === 0 ? 'zero' : null, x1: L, x2: Wd - R, y1: yOf(v), y2: yOf(v), stroke: v === 0 ? pal.fg : '#c4cbd3', 'stroke-dasharray': v === 0 ? null : '3 3' }));
    svg.appendChild(h('text', { x: L - 6, y: yOf(v) + 4, 'text-anchor': 'end', 'font-size': 12, fill: pal.fg }, v > 0 ? `+${v}` : `${v}`));
  }
  svg.appendChild(h('text', { x: L + 6, y: yOf(1) + 14, 'font-size': 12, 'font-weight': 700, fill: pal.right }, '▲ more RIGHT turns'));
  svg.appendChild(h('text', { x: L + 6, y: yOf(-1) - 6, 'font-size': 12, 'font-weight': 700, fill: pal.left }, '▼ more LEFT turns'));
  const pts = points.map((p, i) => ({ ...p, x: xOfI(i) })).filter((p) => Number.isFinite(p.li));
  if (pts.length > 1) {
    svg.appendChild(h('path', { d: pts.map((p, i) => `${i ? 'L' : 'M'}${p.x},${yOf(p.li)}`).join(' '), fill: 'none', stroke: '#2b333d', 'stroke-width': 1.5 }));
  }
  points.forEach((p, i) => {
    const x = xOfI(i);
    svg.appendChild(h('text', { x, y: Hd - B + 18, 'text-anchor': 'middle', 'font-size': 11, fill: pal.fg }, p.day));
    if (Number.isFinite(p.li)) {
      svg.appendChild(h('g', { class: 'dot', dataset: { day: p.day, li: p.li } },
        h('title', {}, `${p.day}: LI ${fmtLI(p.li)} (L ${p.left}, R ${p.right})`),
        h('circle', { cx: x, cy: yOf(p.li), r: 5, fill: '#2b333d', stroke: '#fff', 'stroke-width': 1.2 })));
    }
  });
  return svg;
}
