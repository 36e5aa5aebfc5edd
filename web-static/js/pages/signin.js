// Sign-in with an API token. The token is checked with GET /api/v1/me before it is kept (in
// sessionStorage: it lasts as long as the browser tab and is never written to disk by us).

import { ApiError, get, setToken } from '../api.js';
import { h, mount, notice } from '../dom.js';
import { NEXT_KEY, returnTarget } from '../router.js';

export async function render(el) {
  const pending = sessionStorage.getItem('rotometer.signin-message');
  sessionStorage.removeItem('rotometer.signin-message');
  const msg = h('div', { id: 'signin-message', 'aria-live': 'polite' }, pending ? notice('info', pending) : null);
  const input = h('input', {
    id: 'token', name: 'token', type: 'password', autocomplete: 'off', spellcheck: 'false', required: true,
    'aria-describedby': 'token-help',
  });
  const button = h('button', { type: 'submit', class: 'primary', id: 'signin-submit' }, 'Sign in');
  const form = h('form', {
    class: 'panel',
    onsubmit: async (ev) => {
      ev.preventDefault();
      const token = input.value.trim();
      if (!token) {
        mount(msg, notice('error', 'Paste an API token first.'));
        return;
      }
      button.disabled = true;
      mount(msg, h('p', { class: 'muted' }, 'Checking the token…'));
      try {
        const me = await get('/api/v1/me', { token });
        setToken(token);
        const studies = me.roles?.length ?? 0;
        mount(msg, notice('ok', `Signed in${me.server_admin ? ' as server admin' : ''} (${studies} study role${studies === 1 ? '' : 's'}).`));
        // Back to the page asked for before sign-in (a deep link), else the studies.
        const next = returnTarget(sessionStorage.getItem(NEXT_KEY));
        sessionStorage.removeItem(NEXT_KEY);
        location.hash = next || '#/studies?from=signin';
      } catch (e) {
        const reason = e instanceof ApiError && e.status === 401
          ? [h('strong', {}, 'This token was not accepted. '),
            `The server said: “${e.detail || e.title}”. Check that you pasted the whole token (it is shown once, when it is created) and that it has not been revoked.`]
          : [h('strong', {}, 'Could not sign in. '), e.message];
        mount(msg, notice('error', ...reason));
        input.focus();
        input.select();
      } finally {
        button.disabled = false;
      }
    },
  },
  h('label', { for: 'token' }, 'API token', input),
  h('p', { id: 'token-help', class: 'muted small' },
    'The first token is printed on the server by ', h('code', {}, 'rotometer token create --admin'),
    '; a study’s admins create more for it through the API (', h('code', {}, 'POST /api/v1/studies/{study}/tokens'), '). ',
    'The token stays in this browser tab only, until you sign out or close the tab.'),
  h('div', { class: 'actions' }, button));
  mount(el, h('div', { class: 'signin' }, h('h1', {}, 'Sign in'), msg, form));
  setTimeout(() => input.focus(), 0);
}
