// The dashboard shell: sign-in gate, top navigation, hash routing to the pages.

import { clearToken, getToken, me, setUnauthorizedHandler } from './api.js';
import { h, mount, notice } from './dom.js';
import { NEXT_KEY, link, parseHash, returnTarget } from './router.js';
import { can } from './roles.js';
import * as signin from './pages/signin.js';
import * as studies from './pages/studies.js';
import * as overview from './pages/overview.js';
import * as upload from './pages/upload.js';
import * as recording from './pages/recording.js';
import * as participant from './pages/participant.js';
import * as cohort from './pages/cohort.js';
import * as devices from './pages/devices.js';

const PAGES = { signin, studies, overview, upload, recording, participant, cohort, devices };

const main = document.getElementById('main');
const nav = document.getElementById('nav');
const who = document.getElementById('who');

/** Cleanup of the current page (stops its polling), run before the next page renders. */
let cleanup = null;
/** Counts renders so that a slow page that finishes after the user moved on draws nothing. */
let generation = 0;

/** To the sign-in page; `comeBack` keeps the current page to return to after sign-in. */
function toSignin(comeBack) {
  const next = comeBack ? returnTarget(location.hash) : null;
  if (next) sessionStorage.setItem(NEXT_KEY, next);
  else sessionStorage.removeItem(NEXT_KEY);
  location.hash = '#/signin';
}

function signOut(message, comeBack = false) {
  clearToken();
  sessionStorage.setItem('rotometer.signin-message', message || '');
  toSignin(comeBack);
}

setUnauthorizedHandler((err) => {
  if (location.hash !== '#/signin') signOut(`Your token was not accepted any more (${err.detail || err.title}). Sign in again.`, true);
});

/** The top navigation; `account` is GET /me (the Upload link only for roles that may upload). */
function renderNav(route, account) {
  const study = route.params.study;
  const items = study
    ? [
        ['overview', 'Overview', link('s', study)],
        can(account, study, 'uploader') ? ['upload', 'Upload', link('s', study, 'upload')] : null,
        ['devices', 'Devices & calibrations', link('s', study, 'devices')],
        ['studies', 'Studies', link('studies')],
      ]
    : [];
  mount(nav, items.filter(Boolean).map(([page, label, href]) => h('a', { href, 'aria-current': route.page === page ? 'page' : null }, label)));
  mount(who, getToken()
    ? h('button', { type: 'button', id: 'signout', onclick: () => signOut('Signed out.') }, 'Sign out')
    : null);
}

/** Renders the page of the current hash; `quiet` (a page reloading its data) keeps the old
 * view and the scroll position until the new one is ready instead of showing "Loading…". */
async function render({ quiet = false } = {}) {
  if (cleanup) {
    try {
      cleanup();
    } catch {
      // a failing cleanup must not block navigation
    }
    cleanup = null;
  }
  const gen = ++generation;
  let route = parseHash(location.hash);
  if (!getToken() && route.page !== 'signin') {
    toSignin(true);
    return;
  }
  if (route.page === 'home') {
    location.hash = '#/studies';
    return;
  }
  const account = route.page === 'signin' ? null : await me().catch(() => null);
  if (gen !== generation) return;
  renderNav(route, account);
  if (route.page === 'notfound') {
    mount(main, h('h1', {}, 'Page not found'), h('p', {}, h('a', { href: '#/studies' }, 'Go to the studies')));
    return;
  }
  const page = PAGES[route.page];
  if (!quiet) mount(main, h('p', { class: 'muted', 'aria-busy': 'true' }, 'Loading…'));
  const view = h('div', { class: 'page', 'data-page': route.page });
  try {
    const ctx = {
      params: route.params,
      query: route.query,
      /** True once the user navigated away: long tasks stop updating the page. */
      stale: () => gen !== generation,
      /** Renders this page again with fresh data, quietly. */
      reload: () => {
        if (gen === generation) render({ quiet: true });
      },
      onCleanup: (fn) => {
        const prev = cleanup;
        cleanup = () => {
          if (prev) prev();
          fn();
        };
      },
    };
    await page.render(view, ctx);
    if (gen !== generation) return;
    const y = window.scrollY;
    mount(main, view);
    if (quiet) window.scrollTo(0, y);
    document.title = `${view.querySelector('h1')?.textContent || 'rotometer'} · rotometer`;
  } catch (e) {
    if (gen !== generation) return;
    console.error(e);
    mount(main, h('h1', {}, 'Something went wrong'), notice('error', e.message || String(e)),
      h('p', {}, h('a', { href: '#/studies' }, 'Back to the studies')));
  }
}

window.addEventListener('hashchange', () => render());
render();
