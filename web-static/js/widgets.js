// Widgets shared by several pages: a job's state as a badge, a labelled progress bar.

import { badge, h } from './dom.js';

/** A job state (`queued`, `running`, `succeeded`, `failed`, `dead`) as a coloured badge. */
export function jobStateBadge(state) {
  const kind = { queued: 'neutral', running: 'run', succeeded: 'ok', failed: 'err', dead: 'err' }[state] || 'neutral';
  return badge(state, kind);
}

/** A labelled progress bar for a fraction 0..1. */
export function progressBar(fraction, kind = '') {
  const pct = Math.round(Math.max(0, Math.min(1, fraction || 0)) * 100);
  return h('div', { class: ['progress', kind], role: 'progressbar', 'aria-valuemin': 0, 'aria-valuemax': 100, 'aria-valuenow': pct, title: `${pct} %` },
    h('span', { style: { width: `${pct}%` } }));
}
