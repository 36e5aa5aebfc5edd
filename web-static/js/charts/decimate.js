// Min/max decimation of a uniformly sampled series for drawing.
//
// Why: the server stores the heading at 5 Hz, so a 24-hour recording has ~430 000 points; a
// canvas cannot redraw that on every zoom step smoothly, and a screen has ~1 000–2 000 pixel
// columns anyway. Each pixel column ("bucket") keeps its minimum and maximum, in time order, so
// no turn peak disappears — plain subsampling would drop narrow excursions. Pure function,
// unit-tested in tests/browser/unit/decimate.test.mjs.

/**
 * Index range [i0, i1] (inclusive) of the samples of a series starting at `t0_s` with `rate_hz`
 * and `n` samples that cover [xmin, xmax], widened by one sample on each side so lines run to
 * the plot edges.
 */
export function visibleRange(t0_s, rate_hz, n, xmin, xmax) {
  if (n === 0) return [0, -1];
  const i0 = Math.max(0, Math.floor((xmin - t0_s) * rate_hz) - 1);
  const i1 = Math.min(n - 1, Math.ceil((xmax - t0_s) * rate_hz) + 1);
  return i0 > i1 ? [0, -1] : [i0, i1];
}

/**
 * Decimates `values` (array-like, may hold null/NaN for missing samples) over [xmin, xmax]
 * into at most `buckets` min/max pairs. Returns `{x, y, ymin, ymax, decimated}`: x in s, y with
 * null where a whole bucket is missing (a gap in the drawn line), the finite y range of the
 * visible samples, and whether decimation happened (false = every sample is returned).
 */
export function decimateMinMax(t0_s, rate_hz, values, xmin, xmax, buckets) {
  const n = values.length;
  const [i0, i1] = visibleRange(t0_s, rate_hz, n, xmin, xmax);
  const x = [];
  const y = [];
  let ymin = Infinity;
  let ymax = -Infinity;
  const count = i1 - i0 + 1;
  const dt = 1 / rate_hz;
  if (count <= 0) return { x, y, ymin: NaN, ymax: NaN, decimated: false };
  const finite = (v) => v !== null && v !== undefined && Number.isFinite(v);
  if (count <= 2 * buckets) {
    for (let i = i0; i <= i1; i++) {
      const v = values[i];
      x.push(t0_s + i * dt);
      if (finite(v)) {
        y.push(v);
        if (v < ymin) ymin = v;
        if (v > ymax) ymax = v;
      } else {
        y.push(null);
      }
    }
    return { x, y, ymin, ymax, decimated: false };
  }
  const per = count / buckets;
  for (let b = 0; b < buckets; b++) {
    const s = i0 + Math.floor(b * per);
    const e = Math.min(i1, i0 + Math.floor((b + 1) * per) - 1);
    let lo = Infinity;
    let hi = -Infinity;
    let ilo = -1;
    let ihi = -1;
    for (let i = s; i <= e; i++) {
      const v = values[i];
      if (!finite(v)) continue;
      if (v < lo) {
        lo = v;
        ilo = i;
      }
      if (v > hi) {
        hi = v;
        ihi = i;
      }
    }
    if (ilo < 0) {
      x.push(t0_s + s * dt);
      y.push(null);
      continue;
    }
    if (lo < ymin) ymin = lo;
    if (hi > ymax) ymax = hi;
    if (ilo === ihi) {
      x.push(t0_s + ilo * dt);
      y.push(lo);
    } else if (ilo < ihi) {
      x.push(t0_s + ilo * dt, t0_s + ihi * dt);
      y.push(lo, hi);
    } else {
      x.push(t0_s + ihi * dt, t0_s + ilo * dt);
      y.push(hi, lo);
    }
  }
  return { x, y, ymin, ymax, decimated: true };
}
