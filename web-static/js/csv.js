// CSV writing for the client-side exports (RFC 4180 quoting). Pure, unit-tested.

/** Quotes a field when it holds a comma, quote, CR or LF; null/undefined become empty. */
export function csvField(v) {
  if (v === null || v === undefined) return '';
  const s = typeof v === 'number' ? (Number.isFinite(v) ? String(v) : '') : String(v);
  return /[",\r\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

/** header: [names]; rows: [[values]] → text with CRLF line ends. */
export function toCsv(header, rows) {
  return [header, ...rows].map((r) => r.map(csvField).join(',')).join('\r\n') + '\r\n';
}
