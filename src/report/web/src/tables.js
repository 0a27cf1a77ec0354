// The run's facts as tables: summary figures, parameters, scenario settings, events, warnings,
// signals, and the scenario text. Everything from the files goes in as text (textContent).
import { fmt } from './charts.js';
import { h } from './dom.js';

function cell(v) {
  if (v == null) return '—';
  if (typeof v === 'number') return fmt(v);
  if (typeof v === 'object') return JSON.stringify(v);
  return String(v);
}

function table(headers, rows, cls = '') {
  const t = h('table', { class: cls });
  const tr = h('tr');
  headers.forEach((x) => tr.append(h('th', { text: x })));
  t.append(h('thead', {}, tr));
  const body = h('tbody');
  rows.forEach((r) => {
    const row = h('tr');
    r.forEach((x) => row.append(h('td', { text: cell(x) })));
    body.append(row);
  });
  t.append(body);
  return t;
}

function flatten(obj, prefix = '', out = []) {
  for (const [k, v] of Object.entries(obj || {})) {
    const key = prefix ? `${prefix}.${k}` : k;
    if (v && typeof v === 'object' && !Array.isArray(v)) flatten(v, key, out);
    else out.push([key, v]);
  }
  return out;
}

function paramRows(params) {
  return Object.entries(params || {}).map(([k, p]) =>
    p && typeof p === 'object' && 'value' in p ? [k, p.value, p.unit ?? ''] : [k, p, '']);
}

export function runSection(run, colour) {
  const s = run.summary || {};
  const sec = h('details', { class: 'run', open: '' });
  const sw = h('span', { class: 'swatch' });
  sw.style.background = colour;
  sec.append(h('summary', {}, sw, h('span', { text: run.label })));

  const energy = (e) => `${fmt(e.kinetic)} / ${fmt(e.potential)} / ${fmt(e.total)}`;
  const figures = [
    ['folder', run.dir],
    ['status', s.status],
    ['message', s.message],
    ['final time [s]', s.final_time],
    ['samples (CSV rows)', run.rows],
    ['energy at t=0: kinetic / potential / total [J]', s.energy ? energy(s.energy.initial) : null],
    ['energy at end: kinetic / potential / total [J]', s.energy ? energy(s.energy.final) : null],
    ['max relative energy change', s.energy?.max_relative_drift],
    ['max friction coefficient needed', s.contact?.max_mu_required],
    ['min normal force [N]', s.contact?.min_normal_force],
    ...flatten(s.motor_summary, 'motor'),
    ...flatten(s.integration_error, 'integration error'),
    ...flatten(s.solver, 'solver'),
    ['wall time [s]', s.wall_time_s],
    ['twip version', s.twip_version],
  ].filter(([, v]) => v !== undefined);
  sec.append(h('h3', { text: 'Summary' }), table(['', 'value'], figures, 'kv'));

  sec.append(h('h3', { text: `Events (${(s.events || []).length})` }));
  if ((s.events || []).length) {
    sec.append(table(['name', 't [s]', 'description'],
      s.events.map((e) => [e.name, e.t, e.description])));
  } else sec.append(h('p', { class: 'note', text: 'none' }));

  const warnings = s.warnings || [];
  sec.append(h('h3', { text: `Warnings (${warnings.length})` }));
  if (warnings.length) {
    const ul = h('ul', { class: 'warnings' });
    warnings.forEach((w) => ul.append(h('li', { text: String(w) })));
    sec.append(ul);
  } else sec.append(h('p', { class: 'note', text: 'none' }));

  const cols = h('div', { class: 'cols' });
  cols.append(h('div', {}, h('h3', { text: 'Robot parameters' }),
    table(['name', 'value', 'unit'], paramRows(s.parameters))));
  if (s.motor) {
    cols.append(h('div', {}, h('h3', { text: `Motor (${s.motor.preset ?? ''})` }),
      table(['name', 'value', 'unit'], [...paramRows(s.motor.parameters),
        ['back_emf_side', s.motor.back_emf_side, ''], ['driven', s.motor.driven, '']])));
  }
  cols.append(h('div', {}, h('h3', { text: 'Scenario settings' }),
    table(['key', 'value'], flatten(s.scenario), 'kv')));
  cols.append(h('div', {}, h('h3', { text: 'Initial and final state' }),
    table(['state', 'initial', 'final'], Object.keys(s.initial_state || {}).map((k) =>
      [k, s.initial_state[k], s.final_state ? s.final_state[k] : null]))));
  sec.append(cols);

  sec.append(h('h3', { text: 'Signals' }),
    table(['name', 'unit', 'description', 'points recorded', 'points shown'],
      run.columns.map((c) => [c.name, c.unit, c.description, c.n_full, c.n_shown])));

  sec.append(h('h3', { text: 'scenario.toml' }));
  sec.append(h('pre', { class: 'scenario',
    text: run.scenario_toml || '(no scenario.toml in the run folder)' }));
  return sec;
}
