// Hash routes (`#/s/{study}/r/{recording}`): the server serves one index.html and needs no
// rewrite rules; every view has a link that can be bookmarked or shared (the token is not in it).

/** Route table: pattern segments (":name" captures) → page key. Order matters: first match wins. */
export const ROUTES = [
  ['signin', 'signin'],
  ['studies', 'studies'],
  ['s/:study', 'overview'],
  ['s/:study/upload', 'upload'],
  ['s/:study/r/:recording', 'recording'],
  ['s/:study/p/:participant', 'participant'],
  ['s/:study/c/:cohort', 'cohort'],
  ['s/:study/devices', 'devices'],
];

/**
 * Parses a location hash ("#/s/st_1/c/co_2?vs=co_3") into {page, params, query}; unknown
 * paths (and malformed escapes) give page "notfound", an empty hash gives "home".
 */
export function parseHash(hash) {
  const raw = (hash || '').replace(/^#\/?/, '');
  const [path, qs = ''] = raw.split('?', 2);
  const query = Object.fromEntries(new URLSearchParams(qs));
  let parts;
  try {
    parts = path.split('/').filter(Boolean).map(decodeURIComponent);
  } catch {
    return { page: 'notfound', params: {}, query }; // a malformed escape such as %E0
  }
  if (parts.length === 0) return { page: 'home', params: {}, query };
  for (const [pattern, page] of ROUTES) {
    const pp = pattern.split('/');
    if (pp.length !== parts.length) continue;
    const params = {};
    let ok = true;
    for (let i = 0; i < pp.length; i++) {
      if (pp[i].startsWith(':')) params[pp[i].slice(1)] = parts[i];
      else if (pp[i] !== parts[i]) {
        ok = false;
        break;
      }
    }
    if (ok) return { page, params, query };
  }
  return { page: 'notfound', params: {}, query };
}

/** sessionStorage key of the page asked for before sign-in, where sign-in returns to. */
export const NEXT_KEY = 'rotometer.next';

/**
 * Where to go after sign-in: `hash` when it is one of the dashboard's own pages (a hash route
 * other than sign-in), else null. Anything else (another origin, a path, junk) is ignored.
 */
export function returnTarget(hash) {
  if (typeof hash !== 'string' || !hash.startsWith('#/')) return null;
  const { page } = parseHash(hash);
  return ['signin', 'home', 'notfound'].includes(page) ? null : hash;
}

/** Builds a hash link: link('s', study, 'r', rec) → "#/s/st_1/r/re_2". */
export function link(...parts) {
  let query = '';
  if (parts.length && typeof parts[parts.length - 1] === 'object') {
    const q = new URLSearchParams(parts.pop());
    query = q.toString() ? `?${q}` : '';
  }
  return `#/${parts.map((p) => encodeURIComponent(p)).join('/')}${query}`;
}
