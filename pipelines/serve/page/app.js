// explica serve: the labeling page's behaviour.  The server is the only memory: every label is
// PUT as soon as both of its parts are chosen and shown as saved only once the server answered
// (it fsyncs its journal first); a reload asks the server where this annotator stopped.
// Domains whose labels are sets (view.label_sets, a tasks file's `labels: sets`): a task key or
// button toggles the task in the group's draft set, Space (or the group's Confirm button)
// confirms it, 0 is ∅ at once.
'use strict';
const TOKEN_KEY = 'explica-serve-token';
const NONE = '∅';
const $ = (id) => document.getElementById(id);
const SVG = 'http://www.w3.org/2000/svg';

const app = { token: localStorage.getItem(TOKEN_KEY), annotator: '', plans: 0, index: 0, plan: null,
  step: 0, labels: [], pending: null, finished: false, playing: null, agreement: null, busy: false, nextPlan: null, draft: null };

async function api(method, path, body) {
  const headers = { 'Content-Type': 'application/json' };
  if (app.token) headers.Authorization = 'Bearer ' + app.token;
  let res;
  try {
    res = await fetch(path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  } catch (e) {
    throw Object.assign(new Error('the server cannot be reached: nothing was saved; try again'), { offline: true });
  }
  const text = await res.text();
  const data = text && res.headers.get('Content-Type').startsWith('application/json') ? JSON.parse(text) : text;
  if (!res.ok) throw Object.assign(new Error(data.error || ('HTTP ' + res.status)), { status: res.status });
  return data;
}

function say(message, error) {
  const s = $('status');
  s.textContent = message;
  s.className = error ? 'error' : '';
}

function show(section) {
  for (const id of ['join', 'labeling', 'summary', 'done']) $(id).hidden = id !== section;
  $('session-nav').hidden = section === 'join';
  $('to-label').hidden = section !== 'summary';
  $('to-summary').hidden = section === 'summary';
}

function rate(a) { return a && a.rate !== null ? Math.round(100 * a.rate) + ' %' : '—'; }

// "plan k of n" in the file order; with --order uncertainty|random the server chooses each plan
// (plan.order: its kind and the plan's position among this annotator's), so "plan k · ORDER order".
function planNumber() {
  const o = app.plan && app.plan.order;
  return o ? o.position + ' · ' + o.kind + ' order' : Math.min(app.index + 1, app.plans) + ' of ' + app.plans;
}

function progressLine() {
  $('progress').textContent = app.annotator + ' · plan ' + planNumber() +
    ' · agreement with others so far: ' + rate(app.agreement) +
    (app.agreement && app.agreement.compared ? ' (' + app.agreement.compared + ' steps)' : '');
}

// ---- drawing

function el(tag, attrs, text) {
  const e = document.createElementNS(SVG, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (text !== undefined) e.textContent = text;
  return e;
}

function drawRover(view, i) {
  const sc = view.scene, st = view.states[i], C = 64, W = sc.width * C, H = sc.height * C;
  const svg = el('svg', { width: W, height: H, viewBox: `0 0 ${W} ${H}` });
  const xy = (c) => [(c % sc.width) * C, Math.floor(c / sc.width) * C];
  for (let c = 0; c < sc.width * sc.height; ++c) {
    const [x, y] = xy(c);
    svg.append(el('rect', { x, y, width: C, height: C, fill: sc.obstacles.includes(c) ? '#555' : '#fff', stroke: '#ccc' }));
    svg.append(el('text', { x: x + 3, y: y + 11, 'font-size': 9, fill: '#999' }, sc.cell_names[c]));
  }
  // The rover's path so far.
  const path = view.states.slice(0, i + 1).map((s) => xy(s.rover).map((v) => v + C / 2).join(',')).join(' ');
  svg.append(el('polyline', { points: path, fill: 'none', stroke: '#457b9d', 'stroke-width': 3, 'stroke-dasharray': '5 4', opacity: .6 }));
  for (const c of sc.storage) {
    const [x, y] = xy(c), full = st.stored.includes(c);
    svg.append(el('rect', { x: x + 10, y: y + 10, width: C - 20, height: C - 20, fill: full ? '#8d6e63' : '#fff', stroke: '#5d4037', 'stroke-width': 3 }));
    svg.append(el('text', { x: x + C / 2, y: y + C - 13, 'text-anchor': 'middle', 'font-size': 11, fill: full ? '#fff' : '#5d4037' }, full ? 'stored' : 'storage'));
  }
  for (const c of st.resources) {
    const [x, y] = xy(c);
    svg.append(el('circle', { cx: x + C / 2, cy: y + C / 2, r: 11, fill: '#e9c46a', stroke: '#8a6d00', 'stroke-width': 2 }));
    svg.append(el('text', { x: x + C / 2, y: y + C / 2 + 4, 'text-anchor': 'middle', 'font-size': 11 }, 'R'));
  }
  for (const c of sc.observations) {
    const [x, y] = xy(c), done = st.observed.includes(c);
    svg.append(el('polygon', { points: star(x + C / 2, y + C / 2, 14, 6), fill: done ? '#ddd' : '#e63946', stroke: '#7a1c24' }));
    if (done) svg.append(el('text', { x: x + C / 2, y: y + C - 6, 'text-anchor': 'middle', 'font-size': 10 }, 'observed'));
  }
  const [rx, ry] = xy(st.rover);
  const g = el('g', { transform: `translate(${rx + C / 2},${ry + C / 2})` });
  g.append(el('rect', { x: -15, y: -10, width: 30, height: 20, rx: 5, fill: '#1d3557' }));
  g.append(el('circle', { cx: -9, cy: 12, r: 5, fill: '#333' }));
  g.append(el('circle', { cx: 9, cy: 12, r: 5, fill: '#333' }));
  if (st.loaded) g.append(el('circle', { cx: 0, cy: -14, r: 7, fill: '#e9c46a', stroke: '#8a6d00' }));
  svg.append(g);
  const legend = document.createElement('p');
  legend.className = 'legend';
  legend.textContent = 'Rover (a yellow dot on it: loaded) · R resource to collect · ▢ empty storage, ■ stored · ★ site to observe (grey: observed) · dashes: the way so far';
  return [svg, legend];
}

function star(cx, cy, r1, r2) {
  const p = [];
  for (let k = 0; k < 10; ++k) {
    const r = k % 2 ? r2 : r1, a = Math.PI / 5 * k - Math.PI / 2;
    p.push((cx + r * Math.cos(a)).toFixed(1) + ',' + (cy + r * Math.sin(a)).toFixed(1));
  }
  return p.join(' ');
}

function drawBlocks(view, i) {
  const st = view.states[i], B = 44, gap = 16, towers = st.stacks.length;
  const height = Math.max(view.scene.tower_height + 1, ...st.stacks.map((s) => s.length)) + 2;
  const W = Math.max(towers * (B + gap) + gap, 260), H = height * B + 40;
  const svg = el('svg', { width: W, height: H, viewBox: `0 0 ${W} ${H}` });
  const table = H - 30;
  svg.append(el('rect', { x: 0, y: table, width: W, height: 8, fill: '#8d6e63' }));
  const goalY = table - view.scene.tower_height * B;
  svg.append(el('line', { x1: 0, y1: goalY, x2: W, y2: goalY, stroke: '#2a9d8f', 'stroke-dasharray': '6 4' }));
  svg.append(el('text', { x: 4, y: goalY - 4, 'font-size': 11, fill: '#2a9d8f' }, 'goal: a tower of ' + view.scene.tower_height));
  const block = (x, y, name) => {
    svg.append(el('rect', { x, y, width: B, height: B, fill: '#a8dadc', stroke: '#1d3557', 'stroke-width': 2 }));
    svg.append(el('text', { x: x + B / 2, y: y + B / 2 + 5, 'text-anchor': 'middle', 'font-size': 14 }, name));
  };
  st.stacks.forEach((tower, t) => tower.forEach((name, level) => block(gap + t * (B + gap), table - (level + 1) * B, name)));
  // The gripper, top right, holding a block or open.
  const gx = W - B - gap, gy = 8;
  svg.append(el('line', { x1: gx + B / 2, y1: 0, x2: gx + B / 2, y2: gy + 10, stroke: '#333', 'stroke-width': 3 }));
  svg.append(el('path', { d: `M${gx - 4} ${gy + 22} L${gx - 4} ${gy + 10} L${gx + B + 4} ${gy + 10} L${gx + B + 4} ${gy + 22}`, fill: 'none', stroke: '#333', 'stroke-width': 4 }));
  if (st.held) block(gx, gy + 14, st.held);
  else svg.append(el('text', { x: gx + B / 2, y: gy + 40, 'text-anchor': 'middle', 'font-size': 11 }, 'gripper empty'));
  if (st.declared) svg.append(el('text', { x: W / 2, y: H - 6, 'text-anchor': 'middle', 'font-size': 13, fill: '#2a9d8f' }, 'tower declared'));
  return svg;
}

function drawGeneric(view, i) {
  const st = view.states[i], list = document.createElement('ul');
  list.className = 'atoms';
  list.setAttribute('aria-label', 'atoms true after this action; added in green, deleted struck through');
  const added = new Set(st.added);
  for (const a of st.atoms) {
    const li = document.createElement('li');
    li.textContent = (added.has(a) ? '+ ' : '') + a;
    if (added.has(a)) li.className = 'added';
    list.append(li);
  }
  for (const a of st.deleted) {
    const li = document.createElement('li');
    li.textContent = '− ' + a;
    li.className = 'deleted';
    list.append(li);
  }
  return list;
}

// ---- the plan

function choiceButtons(container, which) {
  container.replaceChildren();
  const tasks = app.plan.view.tasks;
  const make = (task, key) => {
    const b = document.createElement('button');
    b.type = 'button';
    b.dataset.task = task === null ? '' : task;
    b.setAttribute('aria-label', (which === 'current' ? 'Current task: ' : 'Next task: ') + (task === null ? 'none (∅)' : task) + ' (key ' + key + ')');
    b.setAttribute('aria-pressed', 'false');
    b.innerHTML = '';
    b.append(document.createTextNode((task === null ? NONE : task) + ' '));
    const k = document.createElement('kbd');
    k.textContent = key;
    b.append(k);
    b.addEventListener('click', () => choose(which, task));
    container.append(b);
  };
  tasks.forEach((t, k) => make(t, String(k + 1)));
  make(null, '0');
  if (app.plan.view.label_sets) {
    const c = document.createElement('button');
    c.type = 'button';
    c.dataset.confirm = which;
    c.setAttribute('aria-label', 'Confirm the ' + which + ' set of tasks (Space)');
    c.append(document.createTextNode('Confirm set '));
    const k = document.createElement('kbd');
    k.textContent = 'Space';
    c.append(k);
    c.addEventListener('click', () => confirmDraft(which));
    container.append(c);
  }
}

function labelText(l) {
  if (!l) return '';
  const part = (x) => (x.length ? x.join('+') : NONE);
  return '  [' + part(l.current) + ' → ' + part(l.next) + ']';
}

function render() {
  const v = app.plan.view, i = app.step, N = v.actions.length;
  $('plan-title').textContent = 'Plan ' + planNumber() + ' — ' + v.plan_id + ' (' + v.domain + ', ' + N + ' actions)' + (app.finished ? ' · finished' : '');
  $('step-line').textContent = i === 0 ? 'Start (a₀): before the first action. What do you expect first?' : 'Action ' + i + ' of ' + N;
  $('action').textContent = i === 0 ? '(start)' : v.actions[i - 1];
  $('goal').textContent = 'Goal: ' + (v.public_goal.length ? v.public_goal.join(' ') : '—');
  const draw = v.view === 'rover' ? drawRover : v.view === 'blocks' ? drawBlocks : drawGeneric;
  $('scene').replaceChildren(...[draw(v, i)].flat());
  const label = app.labels[i];
  const chosen = app.pending || label || { current: i === 0 ? ['START'] : null, next: null };
  for (const [which, group] of [['current', 'current-buttons'], ['next', 'next-buttons']]) {
    for (const b of $(group).children) {
      if (b.dataset.confirm) { b.disabled = !(app.draft && app.draft.which === which && app.draft.set.length); continue; }
      const value = app.draft && app.draft.which === which ? app.draft.set : chosen[which];
      const on = value !== null && value !== undefined && (b.dataset.task === '' ? value.length === 0 : value.includes(b.dataset.task));
      b.setAttribute('aria-pressed', on ? 'true' : 'false');
    }
  }
  $('current-group').disabled = i === 0 || app.finished;
  $('next-group').disabled = app.finished;
  const needCurrent = i > 0 && !(app.pending && app.pending.current);
  $('current-group').classList.toggle('pending', !app.finished && needCurrent);
  $('next-group').classList.toggle('pending', !app.finished && !needCurrent);
  $('back').disabled = i === 0;
  $('forward').disabled = i >= N || !label;
  $('finish').disabled = app.finished || app.labels.some((l) => !l);
  const items = $('steps').children;
  for (let k = 0; k < items.length; ++k) {
    // Actions not yet reached stay hidden: the annotator, like the paper's subjects, sees the
    // plan unfold and must guess the next task, not read it off the list.
    const seen = k <= i || app.labels[k] || (k > 0 && app.labels[k - 1]);
    items[k].className = k === i ? 'here' : seen ? '' : 'future';
    items[k].textContent = seen ? (k === 0 ? '(start)' : v.actions[k - 1]) + labelText(app.labels[k]) : '…';
  }
  if (items[i]) items[i].scrollIntoView({ block: 'nearest' });
  progressLine();
}

// ---- the explanation of a finished plan (GET /api/plans/K/explanation, stages/explanation.hpp's JSON)

function cell(tr, text) {
  const td = document.createElement('td');
  td.textContent = text;
  tr.append(td);
}

function setText(x) { return x && x.length ? x.join('+') : NONE; }

function showExplanation(data) {
  const e = data.explanation, rows = $('explanation-rows');
  rows.replaceChildren();
  for (const a of e.actions) {
    const tr = document.createElement('tr');
    if (a.inexplicable) tr.className = 'inexplicable';
    cell(tr, a.step);
    cell(tr, a.action);
    cell(tr, a.needs.map((n) => n.fact + ' ← ' + n.from).join('; ') || '—');
    cell(tr, [...a.supports.map((s) => s.to + ' (' + s.fact + ')'), ...a.achieves_goal.map((g) => 'goal ' + g)].join('; ') || 'nothing');
    cell(tr, a.serves_goals.length ? a.serves_goals.map((g) => g.goal + (g.distance === 1 ? ' (achieves it)' : ' in ' + g.distance + ' links')).join('; ') : 'no goal atom of G');
    const l = a.labels;
    cell(tr, l ? setText(l.current) + ' ' + l.current_probability.toFixed(2) + (l.next ? ' · ' + setText(l.next) + ' ' + l.next_probability.toFixed(2) : '') +
      ' · ' + l.empty_probability.toFixed(2) : '—');
    rows.append(tr);
  }
  const odd = e.most_likely_inexplicable.map((k) => k + ' ' + e.actions[k - 1].action + ': ' + e.actions[k - 1].why.join('; '));
  $('explanation-summary').textContent = (e.model ? 'The model: θ ' + e.model.theta.toFixed(2) + ', β ' + e.model.beta.toFixed(2) + '. ' : '') +
    'Goal G: ' + (e.public_goal.join(' ') || '—') + '. ' +
    (odd.length ? 'Likely inexplicable to a watcher: ' + odd.join(' · ') : 'Every action serves a goal atom of G.');
  $('explanation').hidden = false;
}

async function loadExplanation() {
  try {
    showExplanation(await api('GET', '/api/plans/' + app.index + '/explanation'));
  } catch (e) {
    say('no explanation: ' + e.message, true);
  }
}

async function openPlan(index, step) {
  const p = await api('GET', '/api/plans/' + index);
  app.plan = p;
  app.index = index;
  app.labels = p.labels;
  app.finished = p.finished;
  app.pending = null;
  app.draft = null;
  app.step = Math.min(step === undefined ? firstUnlabeled() : step, p.view.actions.length);
  choiceButtons($('current-buttons'), 'current');
  choiceButtons($('next-buttons'), 'next');
  const list = $('steps');
  list.replaceChildren();
  list.start = 0;
  for (let k = 0; k <= p.view.actions.length; ++k) list.append(document.createElement('li'));
  app.nextPlan = null;
  $('next-plan').hidden = true;
  $('explanation').hidden = true;
  show('labeling');
  render();
  say(app.finished ? 'This plan is finished; its labels are final.' : '');
  if (app.finished) await loadExplanation();
}

function firstUnlabeled() {
  const k = app.labels.findIndex((l) => !l);
  return k < 0 ? app.labels.length - 1 : k;
}

function choose(which, task) {
  if (app.finished || app.busy || !app.plan) return;
  if (app.step === 0 && which === 'current') return;
  if (app.plan.view.label_sets && task !== null) {
    const set = app.draft && app.draft.which === which ? app.draft.set : [];
    app.draft = { which, set: set.includes(task) ? set.filter((t) => t !== task) : [...set, task] };
    render();
    return say(which + ' set: ' + (app.draft.set.length ? app.draft.set.join('+') : NONE) + ' — Space to confirm');
  }
  commit(which, task === null ? [] : [task]);
}

// The set drafted for `which` (the group the keys act on when not given) becomes its label.
function confirmDraft(which) {
  if (app.finished || app.busy || !app.plan || !app.plan.view.label_sets) return;
  if (!app.draft || (which && app.draft.which !== which) || !app.draft.set.length)
    return say('choose one or more tasks first (or 0 for ∅)', true);
  const order = app.plan.view.tasks;
  commit(app.draft.which, order.filter((t) => app.draft.set.includes(t)));
}

function commit(which, value) {
  app.draft = null;
  const i = app.step;
  const base = app.pending || { current: i === 0 ? ['START'] : null, next: null };
  app.pending = { ...base, [which]: value };
  if (which === 'current' && app.labels[i] && !app.pending.next && app.pending.current) app.pending.next = null;
  render();
  if (app.pending.current && app.pending.next) save(app.pending);
}

async function save(label) {
  const i = app.step;
  app.busy = true;
  say('saving…');
  try {
    const r = await api('PUT', '/api/labels', { plan_id: app.plan.view.plan_id, step: i, current: label.current, next: label.next });
    app.labels[i] = { current: label.current, next: label.next };
    app.agreement = r.agreement;
    app.pending = null;
    say('saved step ' + i + (i === app.labels.length - 1 ? ' — the last one: press Enter to finish the plan' : ''));
    if (i < app.labels.length - 1) app.step = i + 1;
  } catch (e) {
    app.pending = null;
    say(e.message, true);
  } finally {
    app.busy = false;
    render();
  }
}

async function finishPlan() {
  if (app.finished && app.nextPlan !== null && !app.busy) return nextPlan();
  if (app.finished || app.busy || app.labels.some((l) => !l)) return;
  app.busy = true;
  try {
    const r = await api('POST', '/api/finish', { plan_id: app.plan.view.plan_id });
    const s = await api('GET', '/api/session');
    app.agreement = s.agreement;
    app.finished = true;
    app.nextPlan = r.next_plan;
    app.busy = false;
    render();
    // The plan stays on screen, now explained; Enter (or the button) goes on.
    await loadExplanation();
    $('next-plan').hidden = false;
    say('plan finished and written to the label file; why each action is there is below — press Enter for the next plan');
  } catch (e) {
    app.busy = false;
    say(e.message, true);
  }
}

async function nextPlan() {
  const next = app.nextPlan;
  app.nextPlan = null;
  $('next-plan').hidden = true;
  if (next >= app.plans) return showSummary(true);
  await openPlan(next);
  say('plan ' + next + ' finished and written to the label file');
}

function move(delta) {
  if (!app.plan || app.busy) return;
  const target = app.step + delta;
  if (target < 0 || target > app.plan.view.actions.length) return;
  if (delta > 0 && !app.labels[app.step]) return say('label this action first', true);
  app.step = target;
  app.pending = null;
  app.draft = null;
  render();
}

function togglePlay() {
  if (app.playing) {
    clearInterval(app.playing);
    app.playing = null;
    $('play').textContent = 'Play ';
    $('play').append(Object.assign(document.createElement('kbd'), { textContent: 'p' }));
    $('play').setAttribute('aria-label', 'Play the labeled actions (key p)');
    return;
  }
  // Plays through the labeled actions and stops at the first one waiting for a label.
  app.playing = setInterval(() => {
    if (!app.labels[app.step] || app.step >= app.plan.view.actions.length) return togglePlay();
    move(1);
  }, 700);
  $('play').textContent = 'Pause ';
  $('play').append(Object.assign(document.createElement('kbd'), { textContent: 'p' }));
  $('play').setAttribute('aria-label', 'Pause (key p)');
}

async function showSummary(all_done) {
  const s = await api('GET', '/api/summary');
  $('summary-totals').textContent = s.annotator + ': ' + s.finished + ' of ' + s.plans + ' plans finished; agreement with others ' + rate(s.agreement) +
    ' over ' + s.agreement.compared + ' step comparisons in ' + s.agreement.plans + ' plans.';
  const rows = $('summary-rows');
  rows.replaceChildren();
  for (const r of s.rows) {
    const tr = document.createElement('tr');
    for (const t of [r.index + 1, r.plan_id, r.labeled + ' / ' + r.steps, r.finished ? 'yes' : 'no', r.other_annotators, rate(r.agreement)]) {
      const td = document.createElement('td');
      td.textContent = t;
      tr.append(td);
    }
    const td = document.createElement('td'), b = document.createElement('button');
    b.textContent = r.finished ? 'Review' : 'Label';
    b.setAttribute('aria-label', (r.finished ? 'Review plan ' : 'Label plan ') + (r.index + 1));
    b.addEventListener('click', () => openPlan(r.index, r.finished ? 0 : undefined));
    td.append(b);
    tr.append(td);
    rows.append(tr);
  }
  app.agreement = s.agreement;
  show('summary');
  if (all_done === true) $('summary-title').textContent = 'All plans labeled — summary';
  progressLine();
}

async function resume() {
  try {
    const s = await api('GET', '/api/session');
    app.annotator = s.annotator;
    app.plans = s.plans;
    app.agreement = s.agreement;
    if (s.position.plan >= s.plans) return showSummary(true);
    await openPlan(s.position.plan, s.position.step);
  } catch (e) {
    if (e.status === 401) {
      localStorage.removeItem(TOKEN_KEY);
      app.token = null;
      show('join');
      $('annotator-id').focus();
    } else {
      show('join');
      say(e.message, true);
    }
  }
}

$('join-form').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  try {
    const r = await api('POST', '/api/join', { annotator: $('annotator-id').value.trim() });
    app.token = r.token;
    localStorage.setItem(TOKEN_KEY, r.token);
    await resume();
  } catch (e) {
    alertJoin(e.message);
  }
});

function alertJoin(message) {
  let p = $('join-error');
  if (!p) {
    p = document.createElement('p');
    p.id = 'join-error';
    p.className = 'error';
    p.setAttribute('role', 'alert');
    $('join').append(p);
  }
  p.textContent = message;
}

$('back').addEventListener('click', () => move(-1));
$('forward').addEventListener('click', () => move(1));
$('play').addEventListener('click', togglePlay);
$('finish').addEventListener('click', finishPlan);
$('next-plan').addEventListener('click', () => { if (app.nextPlan !== null) nextPlan(); });
$('to-summary').addEventListener('click', () => showSummary(false));
$('to-label').addEventListener('click', resume);

document.addEventListener('keydown', (ev) => {
  if (ev.target && ev.target.tagName === 'INPUT') return;
  if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
  if ($('labeling').hidden) {
    if (ev.key === 's' && !$('session-nav').hidden) showSummary(false);
    return;
  }
  const tasks = app.plan ? app.plan.view.tasks : [];
  if (/^[0-9]$/.test(ev.key)) {
    const k = Number(ev.key);
    if (k > tasks.length) return say('no task ' + k + ' (1…' + tasks.length + ', 0 for ∅)', true);
    const task = k === 0 ? null : tasks[k - 1];
    const which = app.step > 0 && !(app.pending && app.pending.current) ? 'current' : 'next';
    ev.preventDefault();
    return choose(which, task);
  }
  if (ev.key === ' ' && app.plan && app.plan.view.label_sets) { ev.preventDefault(); return confirmDraft(); }
  if (ev.key === 'ArrowLeft') { ev.preventDefault(); return move(-1); }
  if (ev.key === 'ArrowRight') { ev.preventDefault(); return move(1); }
  if (ev.key === 'p') return togglePlay();
  if (ev.key === 's') return showSummary(false);
  if (ev.key === 'Enter' && !(ev.target && ev.target.tagName === 'BUTTON')) { ev.preventDefault(); return finishPlan(); }
});

if (app.token) resume();
else { show('join'); $('annotator-id').focus(); }
