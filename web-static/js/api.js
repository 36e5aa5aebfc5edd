// The study server's REST API (`/api/v1`, same origin). Every request carries the signed-in
// token; errors arrive as application/problem+json and become ApiError with the server's detail.

const TOKEN_KEY = 'rotometer.token';

/** The API token of this browser tab (sessionStorage: gone when the tab closes). */
export function getToken() {
  return sessionStorage.getItem(TOKEN_KEY);
}

export function setToken(token) {
  sessionStorage.setItem(TOKEN_KEY, token);
}

export function clearToken() {
  sessionStorage.removeItem(TOKEN_KEY);
}

/** GET /api/v1/me of the current token ({token_id, server_admin, roles}), asked once per token. */
let meOf = { token: null, answer: null };
export function me() {
  const token = getToken();
  if (meOf.token !== token || !meOf.answer) {
    const answer = get('/api/v1/me').catch((e) => {
      if (meOf.answer === answer) meOf = { token: null, answer: null };
      throw e;
    });
    meOf = { token, answer };
  }
  return meOf.answer;
}

/** A failed request: HTTP status (0 = no answer), the problem's title and detail, its issues. */
export class ApiError extends Error {
  constructor(status, title, detail, issues = []) {
    super(detail ? `${title}: ${detail}` : title);
    this.status = status;
    this.title = title;
    this.detail = detail;
    this.issues = issues;
  }
}

/** Called when any request answers 401 (the token expired or was revoked): the app signs out. */
let onUnauthorized = () => {};
export function setUnauthorizedHandler(fn) {
  onUnauthorized = fn;
}

/** Turns a non-2xx response into an ApiError, reading a problem+json body when there is one. */
async function problem(res) {
  let title = res.statusText || `HTTP ${res.status}`;
  let detail = '';
  let issues = [];
  try {
    const body = await res.json();
    title = body.title || title;
    detail = body.detail || '';
    issues = body.issues || [];
  } catch {
    // Not JSON (a proxy's error page): keep the status text.
  }
  return new ApiError(res.status, title, detail, issues);
}

/** Parses an XMLHttpRequest's error body the same way. */
export function xhrProblem(xhr) {
  let title = xhr.statusText || `HTTP ${xhr.status}`;
  let detail = '';
  let issues = [];
  try {
    const body = JSON.parse(xhr.responseText);
    title = body.title || title;
    detail = body.detail || '';
    issues = body.issues || [];
  } catch {
    // keep the status text
  }
  return new ApiError(xhr.status, title, detail, issues);
}

/**
 * One JSON request. `token` overrides the stored token (sign-in checks a token before storing
 * it). Network failures become ApiError(0, …).
 */
export async function request(method, path, { body, token, raw = false, signal } = {}) {
  const headers = { Accept: 'application/json' };
  const t = token ?? getToken();
  if (t) headers.Authorization = `Bearer ${t}`;
  let payload;
  if (body !== undefined) {
    headers['Content-Type'] = 'application/json';
    payload = JSON.stringify(body);
  }
  let res;
  try {
    res = await fetch(path, { method, headers, body: payload, signal });
  } catch (e) {
    if (e.name === 'AbortError') throw e;
    throw new ApiError(0, 'The server did not answer', `${e.message}. Is rotometer serve running?`);
  }
  if (!res.ok) {
    const err = await problem(res);
    if (res.status === 401 && token === undefined) onUnauthorized(err);
    throw err;
  }
  if (raw) return res;
  if (res.status === 204) return null;
  return res.json();
}

export const get = (path, opts) => request('GET', path, opts);
export const post = (path, body, opts = {}) => request('POST', path, { ...opts, body });

/** Every item of a paged list (`{items, next_offset}`), following next_offset. */
export async function listAll(path, { pageSize = 1000, max = 100000 } = {}) {
  const sep = path.includes('?') ? '&' : '?';
  const out = [];
  let offset = 0;
  while (offset !== null && out.length < max) {
    const page = await get(`${path}${sep}limit=${pageSize}&offset=${offset}`);
    out.push(...page.items);
    offset = page.next_offset ?? null;
  }
  return out;
}

/**
 * Sends a file as the raw request body with XMLHttpRequest, because fetch() reports no upload
 * progress. `onProgress(loaded, total)` is called while the bytes go out. Resolves with
 * `{status, body}` for 2xx, rejects with ApiError otherwise.
 */
export function uploadFile(method, path, file, { onProgress, contentType = 'application/octet-stream' } = {}) {
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open(method, path);
    const t = getToken();
    if (t) xhr.setRequestHeader('Authorization', `Bearer ${t}`);
    xhr.setRequestHeader('Content-Type', contentType);
    xhr.setRequestHeader('Accept', 'application/json');
    if (onProgress) {
      xhr.upload.addEventListener('progress', (e) => onProgress(e.loaded, e.lengthComputable ? e.total : file.size));
    }
    xhr.addEventListener('load', () => {
      if (xhr.status >= 200 && xhr.status < 300) {
        let body = null;
        try {
          body = JSON.parse(xhr.responseText);
        } catch {
          body = null;
        }
        resolve({ status: xhr.status, body });
      } else {
        const err = xhrProblem(xhr);
        if (xhr.status === 401) onUnauthorized(err);
        reject(err);
      }
    });
    xhr.addEventListener('error', () => reject(new ApiError(0, 'Upload failed', 'the connection to the server was lost')));
    xhr.addEventListener('abort', () => reject(new ApiError(0, 'Upload cancelled', '')));
    xhr.send(file);
  });
}

/**
 * Downloads an authenticated file (the CSV exports need the Authorization header, which a plain
 * link cannot send) and saves it under `name`.
 */
export async function download(path, name) {
  const res = await request('GET', path, { raw: true });
  const blob = await res.blob();
  saveBlob(blob, name);
}

/** Offers a Blob as a download. */
export function saveBlob(blob, name) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}

/** Polls a job until it leaves queued/running. `onUpdate(job)` sees every state. */
export async function waitForJob(jobId, { onUpdate, intervalMs = 500, signal } = {}) {
  for (;;) {
    const job = await get(`/api/v1/jobs/${encodeURIComponent(jobId)}`, { signal });
    if (onUpdate) onUpdate(job);
    if (job.state !== 'queued' && job.state !== 'running') return job;
    await new Promise((r) => setTimeout(r, intervalMs));
    if (signal?.aborted) throw new DOMException('aborted', 'AbortError');
  }
}

/** URL path segment escaping for ids. */
export const seg = (s) => encodeURIComponent(s);
