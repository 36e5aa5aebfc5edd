// Number and time formatting, one place for every page so the same value reads the same
// everywhere. Pure functions (unit-tested in tests/browser/unit/).

/** Laterality index (R − L)/(R + L) with sign and 2 decimals; "—" when undefined. */
export function fmtLI(li) {
  if (li === null || li === undefined || !Number.isFinite(li)) return '—';
  const s = li.toFixed(2);
  if (s === '0.00' || s === '-0.00') return '0.00'; // no sign for what rounds to zero, either way
  return li > 0 ? `+${s}` : s;
}

/** Which way an LI leans, in words: LI < 0 = more left turns. */
export function liLean(li) {
  if (li === null || li === undefined || !Number.isFinite(li)) return 'no turns';
  if (li < 0) return 'more left';
  if (li > 0) return 'more right';
  return 'balanced';
}

/** A p-value with 2 significant digits, "< 0.001" below that. */
export function fmtP(p) {
  if (p === null || p === undefined || !Number.isFinite(p)) return '—';
  if (p < 0.001) return '< 0.001';
  return String(Number(p.toPrecision(2)));
}

/** A count with thin thousands separators. */
export function fmtInt(n) {
  if (n === null || n === undefined || !Number.isFinite(n)) return '—';
  return Math.round(n).toLocaleString('en-GB');
}

/** A number with `digits` decimals, "—" when missing. */
export function fmtNum(x, digits = 2) {
  if (x === null || x === undefined || !Number.isFinite(x)) return '—';
  return x.toFixed(digits);
}

/** Hours with 2 decimals, from seconds. */
export function fmtHours(seconds) {
  if (seconds === null || seconds === undefined || !Number.isFinite(seconds)) return '—';
  return `${(seconds / 3600).toFixed(2)} h`;
}

/** A duration in seconds as "1 h 02 min", "3 min 05 s" or "12.3 s". */
export function fmtDuration(seconds) {
  if (seconds === null || seconds === undefined || !Number.isFinite(seconds)) return '—';
  const s = Math.max(0, seconds);
  if (s < 60) return `${s.toFixed(1)} s`;
  const total = Math.round(s);
  const hh = Math.floor(total / 3600);
  const mm = Math.floor((total % 3600) / 60);
  const ss = total % 60;
  if (hh > 0) return `${hh} h ${String(mm).padStart(2, '0')} min`;
  return `${mm} min ${String(ss).padStart(2, '0')} s`;
}

/** Seconds from the recording start as h:mm:ss (axis labels), with tenths below a minute span. */
export function fmtClock(seconds, withTenths = false) {
  if (!Number.isFinite(seconds)) return '';
  const neg = seconds < 0;
  let s = Math.abs(seconds);
  const hh = Math.floor(s / 3600);
  s -= hh * 3600;
  const mm = Math.floor(s / 60);
  s -= mm * 60;
  const ss = withTenths ? s.toFixed(1).padStart(4, '0') : String(Math.floor(s)).padStart(2, '0');
  return `${neg ? '−' : ''}${hh}:${String(mm).padStart(2, '0')}:${ss}`;
}

/** Bytes as B/KB/MB/GB (powers of 1024). */
export function fmtBytes(n) {
  if (n === null || n === undefined || !Number.isFinite(n)) return '—';
  const units = ['B', 'KB', 'MB', 'GB', 'TB'];
  let i = 0;
  let v = n;
  while (v >= 1024 && i < units.length - 1) {
    v /= 1024;
    i += 1;
  }
  return i === 0 ? `${v} B` : `${v.toFixed(v < 10 ? 1 : 0)} ${units[i]}`;
}

/** An RFC 3339 instant as "2026-11-01 14:03" (UTC, as stored), "—" when missing. */
export function fmtInstant(s) {
  if (!s) return '—';
  const m = /^(\d{4}-\d{2}-\d{2})[T ](\d{2}:\d{2})/.exec(s);
  return m ? `${m[1]} ${m[2]}` : s;
}

/** The calendar date (YYYY-MM-DD) of an RFC 3339 instant, as written (no time-zone shift). */
export function dateOf(s) {
  const m = /^(\d{4}-\d{2}-\d{2})/.exec(s || '');
  return m ? m[1] : null;
}

/** Percent from a fraction. */
export function fmtPercent(x, digits = 0) {
  if (x === null || x === undefined || !Number.isFinite(x)) return '—';
  return `${(x * 100).toFixed(digits)} %`;
}

/** Laterality index from counts, as the core defines it: (R − L)/(R + L), null without turns. */
export function lateralityIndex(left, right) {
  const n = left + right;
  return n > 0 ? (right - left) / n : null;
}
