// The studies this token can see; a server admin can create one here.

import { get, listAll, post } from '../api.js';
import { h, mount, notice, table } from '../dom.js';
import { fmtInstant } from '../format.js';
import { link } from '../router.js';

export async function render(el, ctx) {
  const [me, studies] = await Promise.all([get('/api/v1/me'), listAll('/api/v1/studies')]);
  if (ctx.query.from === 'signin' && studies.length === 1) {
    location.replace(link('s', studies[0].id));
    return;
  }
  const roleOf = (id) => me.roles.find((r) => r.study_id === id)?.role || (me.server_admin ? 'server admin' : '');
  const list = studies.length
    ? h('div', { class: 'table-wrap' }, table([
        { label: 'Study', cell: (s) => h('a', { href: link('s', s.id) }, s.name) },
        { label: 'Description', cell: (s) => s.description || '' },
        { label: 'Your role', cell: (s) => roleOf(s.id) },
        { label: 'Created', cell: (s) => fmtInstant(s.created_at) },
      ], studies, { id: 'studies-table' }))
    : notice('info', me.server_admin ? 'No study yet: create the first one below.' : 'This token has no role in any study yet. Ask a study admin for access.');

  let create = null;
  if (me.server_admin) {
    const msg = h('div', { 'aria-live': 'polite' });
    const name = h('input', { id: 'new-study-name', required: true, maxlength: 200 });
    const desc = h('input', { id: 'new-study-description', maxlength: 1000 });
    create = h('form', {
      class: 'panel',
      onsubmit: async (ev) => {
        ev.preventDefault();
        try {
          const s = await post('/api/v1/studies', { name: name.value.trim(), description: desc.value.trim() || null });
          location.hash = link('s', s.id);
        } catch (e) {
          mount(msg, notice('error', e.message));
        }
      },
    }, h('h2', {}, 'New study'),
    h('div', { class: 'form-row' }, h('label', {}, 'Name', name), h('label', {}, 'Description (optional)', desc),
      h('button', { type: 'submit', class: 'primary' }, 'Create study')), msg);
  }
  mount(el, h('h1', {}, 'Studies'), list, create);
}
