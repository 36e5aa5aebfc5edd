// A calibration session's blocks on a time line (the quality report's `timeline`, which
// `rotometer calibrate --check` prints too) and the protocol steps to repeat. Pure functions
// (unit-tested in tests/browser/unit/calibration.test.mjs); the devices page renders them.

/**
 * The time line of a quality report: its `timeline` when it has one; for a report written
 * before timelines existed, one built from its `blocks`, the reasons that name a block, and the
 * gyroscope's per-block turns (same fields and verdicts as the server's).
 */
export function timelineRows(q) {
  if (!q) return [];
  if (Array.isArray(q.timeline) && q.timeline.length) return q.timeline;
  const reasons = q.verdict?.reasons || [];
  const turns = q.gyroscope?.turns || [];
  return (q.blocks || []).map((b, i) => {
    const mine = reasons.filter((r) => r.block === i);
    const turn = turns.find((t) => t.block === i);
    const used = b.kind === 'static' || (b.kind === 'rotation' && !!turn?.used) || (b.kind === 'free_rotation' && (q.magnetometer?.samples || 0) > 0);
    let verdict = 'unused';
    if (mine.some((r) => r.fatal)) verdict = 'failed';
    else if (mine.length || (b.kind === 'rotation' && !used)) verdict = 'warning';
    else if (used) verdict = 'ok';
    return {
      block: i, kind: b.kind, start_s: b.start_s, end_s: b.end_s, up: b.up, axis: b.axis, direction: b.direction,
      turns: turn?.measured_turns, error_deg: turn?.error_deg, start_edge: b.start_edge, end_edge: b.end_edge,
      used, verdict, reasons: mine.map((r) => r.code), reason: mine.length ? mine.map((r) => r.message).join('; ') : undefined,
    };
  });
}

/** What a block is, in a few characters: "+z up" (a face), "−z turns, +z up" (a rotation). */
export function blockWhat(e) {
  if (e.kind === 'static') return e.up ? `${e.up} up` : '';
  if (e.kind === 'rotation' && e.axis && e.direction) {
    return `${e.direction === 'positive' ? '+' : '−'}${e.axis} turns${e.up ? `, ${e.up} up` : ''}`;
  }
  return '';
}

/** Human name of a block kind. */
export function kindName(kind) {
  return { static: 'face (static)', rotation: 'rotation', free_rotation: 'free rotation', transition: 'transition' }[kind] || String(kind);
}

/** The protocol steps to repeat (the report's `repeat`; none for reports without it). */
export function repeatSteps(q) {
  return Array.isArray(q?.repeat) ? q.repeat : [];
}

/**
 * Segments of a horizontal time-line bar: per row, its position and width in percent of the
 * session (rows overlap where a rotation block holds a pause), kind and verdict.
 */
export function barSegments(rows, durationS) {
  const t0 = rows.length ? Math.min(...rows.map((r) => r.start_s)) : 0;
  const total = durationS > 0 ? durationS : Math.max(1e-9, ...rows.map((r) => r.end_s - t0));
  return rows.map((r) => ({
    block: r.block,
    kind: r.kind,
    verdict: r.verdict,
    left_pct: (100 * (r.start_s - t0)) / total,
    width_pct: Math.max(0.15, (100 * (r.end_s - r.start_s)) / total),
  }));
}
