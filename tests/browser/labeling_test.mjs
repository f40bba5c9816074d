// The labeling page in a real browser (issue 12): headless Chromium from Debian driven by
// puppeteer-core.  One annotator labels a whole rover plan with the keyboard only; the page is
// reloaded mid-plan and must resume at the same action; the server is SIGKILLed mid-plan and
// restarted, the page reloaded again, and labeling finishes; the finished plan is then explained
// (one row per action, issue 22) until Enter moves on.  With --order uncertainty (issue 37) two
// annotators at once get different plans and the journal says why.  Then `explica labels import` and
// `explica measure` on the label file must give exactly the labels that were typed.  Also writes
// PNG screenshots of the rover, blocks and generic views and prints the load time of a plan of
// about 200 actions (reported, not asserted).
//   node labeling_test.mjs EXPLICA_BINARY ARTIFACT_DIR
// Exit 0 pass, 1 fail, 77 skip (ctest SKIP_RETURN_CODE): only when Chromium cannot start.
import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const SKIP = 77;
const [explicaArg, artifactsArg] = process.argv.slice(2);
const explica = explicaArg && path.resolve(explicaArg), artifacts = artifactsArg && path.resolve(artifactsArg);
if (!explica || !artifacts) {
  console.error('usage: node labeling_test.mjs EXPLICA_BINARY ARTIFACT_DIR');
  process.exit(2);
}
let puppeteer;
try {
  puppeteer = (await import('puppeteer-core')).default;
} catch (e) {
  console.error('puppeteer-core is not installed: run `npm ci` in tests/browser (cmake/bootstrap does it): ' + e.message);
  process.exit(1);
}
const chromium = process.env.EXPLICA_CHROMIUM || '/usr/bin/chromium';
fs.mkdirSync(artifacts, { recursive: true });
const work = fs.mkdtempSync(path.join(os.tmpdir(), 'explica-browser-'));
const servers = new Set();
let browser;

function fail(message) {
  console.error('FAIL: ' + message);
  cleanup();
  process.exit(1);
}
function check(condition, message) { if (!condition) fail(message); }
function cleanup() {
  for (const s of servers) try { s.kill('SIGKILL'); } catch {}
  if (browser) browser.process()?.kill('SIGKILL');
  fs.rmSync(work, { recursive: true, force: true });
}
function run(...args) { return execFileSync(explica, args, { cwd: work, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] }); }

// Starts `explica serve`; resolves with {proc, port} once it printed its address.
function serve(args) {
  return new Promise((resolve, reject) => {
    const proc = spawn(explica, ['serve', ...args], { cwd: work, stdio: ['ignore', 'ignore', 'pipe'] });
    servers.add(proc);
    let err = '';
    const timer = setTimeout(() => reject(new Error('explica serve did not start: ' + err)), 15000);
    proc.stderr.on('data', (d) => {
      err += d;
      const m = /http:\/\/127\.0\.0\.1:(\d+)\//.exec(err);
      if (m) { clearTimeout(timer); resolve({ proc, port: Number(m[1]) }); }
    });
    proc.on('exit', (code) => { servers.delete(proc); clearTimeout(timer); if (!/http:/.test(err)) reject(new Error(`explica serve exited ${code}: ${err}`)); });
  });
}
function kill9(server) { return new Promise((r) => { server.proc.on('exit', r); server.proc.kill('SIGKILL'); }); }

// ---- data: two small rover plans to label, heavy-blocks plans, a ~200-action rover plan
// Plans of 14 and 17 actions: long enough to reload and kill mid-plan, short enough for a ~30 s test.
run('generate', '--count', '2', '--seed', '11', '--first-index', '3', '--max-hidden', '1', '-o', 'rover-problems.rec');
run('stage', 'solve', '--in', 'problems=rover-problems.rec', '-o', 'rover-plans.rec', '-p', 'search=ff', '-p', 'threads=1');
run('generate', '--domain', 'blocks', '--count', '1', '--seed', '3', '--tower-height', '3', '--extra-blocks', '2', '-o', 'blocks-problems.rec');
run('stage', 'solve', '--in', 'problems=blocks-problems.rec', '-o', 'blocks-plans.rec', '-p', 'search=ff', '-p', 'threads=1');
// Seed 3: seed 1's 12x12 task is one FF 2.3's enforced hill-climbing cannot climb within solve's default
// limits (FF 2.3 itself was still on a plateau at 120 s); seed 3's plan has 209 actions.
run('generate', '--count', '1', '--seed', '3', '--grid', '12x12', '--observations', '8-8', '--resources', '8-8', '--storage', '8-8', '--hidden', '3-3', '-o', 'long-problems.rec');
run('stage', 'solve', '--in', 'problems=long-problems.rec', '-o', 'long-plans.rec', '-p', 'search=ff', '-p', 'threads=1');
const roverPlans = run('records', 'cat', 'rover-plans.rec').trim().split('\n').map((l) => JSON.parse(l));
const plan = roverPlans[0];
const N = plan.actions.length;
const TASKS = ['COLLECT', 'STORE', 'OBSERVE'];
// The labels to type: a fixed pattern over keys 0 (∅) .. 3, so every button gets used.
const keyOf = (i, part) => (part === 'current' ? (3 * i + 1) % 4 : (5 * i + 2) % 4);
const taskOf = (k) => (k === 0 ? [] : [TASKS[k - 1]]);
const expected = [];
for (let i = 0; i <= N; ++i)
  expected.push({ current: i === 0 ? ['START'] : taskOf(keyOf(i, 'current')), next: taskOf(keyOf(i, 'next')) });

// ---- browser
const launchArgs = ['--no-first-run', '--disable-gpu', '--disable-dev-shm-usage'];
if (process.getuid && process.getuid() === 0) launchArgs.push('--no-sandbox');  // root: Chromium refuses the sandbox
try {
  browser = await puppeteer.launch({ executablePath: chromium, headless: true, args: launchArgs, timeout: 20000 });
} catch (e) {
  console.log(`SKIP: Chromium (${chromium}) cannot start: ${e.message.split('\n')[0]}`);
  cleanup();
  process.exit(SKIP);
}

try {
  const started = Date.now();
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 860 });
  page.setDefaultTimeout(10000);
  let server = await serve(['--plans', 'rover-plans.rec', '--labels', 'labels.jsonl', '--port', '0']);
  const url = `http://127.0.0.1:${server.port}/`;
  await page.goto(url);
  await page.waitForSelector('#annotator-id', { visible: true });
  await page.type('#annotator-id', 'alice');
  await page.keyboard.press('Enter');
  await page.waitForSelector('#labeling:not([hidden])');
  const text = (sel) => page.$eval(sel, (e) => e.textContent);
  check((await text('#progress')).includes('plan 1 of 2'), 'progress shows "plan 1 of 2": ' + (await text('#progress')));

  // Every button has an aria-label and is reachable with Tab (no tabindex=-1, none hidden from it).
  const unlabeled = await page.$$eval('button', (bs) => bs.filter((b) => !b.getAttribute('aria-label')).map((b) => b.outerHTML));
  check(unlabeled.length === 0, 'buttons without aria-label: ' + unlabeled.join(' '));
  const untabbable = await page.$$eval('button, input', (bs) => bs.filter((b) => b.tabIndex < 0).length);
  check(untabbable === 0, 'controls out of the Tab order: ' + untabbable);

  // Types the label of step i with the keyboard and waits until the server acknowledged it.
  async function labelStep(i) {
    const atStep = await page.$eval('#step-line', (e) => e.textContent);
    check(i === 0 ? atStep.startsWith('Start') : atStep.startsWith(`Action ${i} of ${N}`), `at step ${i}, the page shows "${atStep}"`);
    if (i > 0) await page.keyboard.press(String(keyOf(i, 'current')));
    await page.keyboard.press(String(keyOf(i, 'next')));
    await page.waitForFunction((k) => document.getElementById('status').textContent.startsWith('saved step ' + k), {}, i);
  }

  const reloadAt = Math.floor(N / 3), killAt = Math.floor((2 * N) / 3);
  for (let i = 0; i < reloadAt; ++i) await labelStep(i);
  await page.screenshot({ path: path.join(artifacts, 'rover-view.png') });

  // Reload mid-plan: the page resumes at the first unlabeled action.
  await page.reload();
  await page.waitForSelector('#labeling:not([hidden])');
  check((await text('#step-line')).startsWith(`Action ${reloadAt} of ${N}`), 'after reload the page resumes at action ' + reloadAt + ', shows ' + (await text('#step-line')));
  for (let i = reloadAt; i < killAt; ++i) await labelStep(i);

  // SIGKILL the server mid-plan, restart it on the same port: nothing acknowledged is lost.
  await kill9(server);
  server = await serve(['--plans', 'rover-plans.rec', '--labels', 'labels.jsonl', '--port', String(server.port)]);
  await page.reload();
  await page.waitForSelector('#labeling:not([hidden])');
  check((await text('#step-line')).startsWith(`Action ${killAt} of ${N}`), 'after the restart the page resumes at action ' + killAt + ', shows ' + (await text('#step-line')));
  for (let i = killAt; i <= N; ++i) await labelStep(i);
  check(await page.$eval('#explanation', (e) => e.hidden), 'the explanation is hidden while the plan is being labeled');
  await page.keyboard.press('Enter');  // finish the plan
  // Finished: the plan stays on screen, explained (GET /api/plans/0/explanation): one row per
  // action with its causal links, the goal atoms it serves, and the summary line.
  await page.waitForSelector('#explanation:not([hidden])');
  const rows = await page.$$eval('#explanation-rows tr', (trs) => trs.map((tr) => [...tr.children].map((td) => td.textContent)));
  check(rows.length === N, `the explanation has one row per action: ${rows.length} rows for ${N} actions`);
  check(rows.every((r, k) => r[0] === String(k + 1) && r[1] === plan.actions[k]), 'explanation rows name the plan\'s actions in order: ' + JSON.stringify(rows.slice(0, 2)));
  check(rows.some((r) => r[4] !== 'no goal atom of G'),
    'some action serves a goal atom: ' + JSON.stringify(rows.map((r) => r[4])));
  check(rows.every((r) => r[2].includes('←')), 'every action names what it needs and from whom (← action, 0 = start)');
  check((await text('#explanation-summary')).includes('Goal G:'), 'explanation summary: ' + (await text('#explanation-summary')));
  await page.screenshot({ path: path.join(artifacts, 'explanation-view.png'), fullPage: true });
  await page.keyboard.press('Enter');  // on to the next plan
  await page.waitForFunction(() => document.getElementById('progress').textContent.includes('plan 2 of 2'));
  check(await page.$eval('#explanation', (e) => e.hidden), 'the next plan opens without an explanation');

  // The summary page.
  await page.keyboard.press('s');
  await page.waitForSelector('#summary:not([hidden])');
  check((await text('#summary-totals')).includes('1 of 2 plans finished'), 'summary: ' + (await text('#summary-totals')));
  await page.screenshot({ path: path.join(artifacts, 'summary-view.png') });
  await kill9(server);
  const labelingSeconds = (Date.now() - started) / 1000;

  // The label file gives back exactly what was typed: through labels import, and through measure.
  const want = { plan_id: plan.plan_id, labels: expected };
  fs.writeFileSync(path.join(work, 'expected.jsonl'), JSON.stringify(want) + '\n');
  run('labels', 'import', 'rover-plans.rec', 'labels.jsonl', '--skip-unlabeled', '-o', 'labeled.rec');
  const exported = run('labels', 'export', 'labeled.rec').trim().split('\n').map((l) => JSON.parse(l));
  check(exported.length === 1, 'one labeled plan imported, got ' + exported.length);
  check(JSON.stringify(exported[0]) === JSON.stringify(want),
    'imported labels differ from the typed ones:\n got  ' + JSON.stringify(exported[0]) + '\n want ' + JSON.stringify(want));
  const measured = run('measure', 'labels.jsonl'), measuredWant = run('measure', 'expected.jsonl');
  check(measured === measuredWant, `measure differs: ${measured} vs ${measuredWant}`);
  console.log(`labeled ${N + 1} steps of ${plan.plan_id} with the keyboard, through a reload and a SIGKILL: ${labelingSeconds.toFixed(1)} s; measure: ${measured.trim()}`);

  // A new page on server `s`, joined as `annotator`, showing the first plan; `context` (a browser
  // context of its own) for a second annotator of the same server, whose page must not share
  // the first one's stored token.
  async function joinedPage(s, annotator, context = browser) {
    const p = await context.newPage();
    await p.setViewport({ width: 1280, height: 860 });
    await p.goto(`http://127.0.0.1:${s.port}/`);
    await p.waitForSelector('#annotator-id', { visible: true });
    await p.type('#annotator-id', annotator);
    await p.keyboard.press('Enter');
    await p.waitForSelector('#labeling:not([hidden])');
    return p;
  }

  // --order uncertainty (issue 37): two annotators at once get different plans, each the one the
  // model is least sure of; one labels hers with the keyboard and finishes; no plan is left for
  // her (the other is his), so the summary follows; the journal says why each plan was chosen and
  // a retraining from her labels (--retrain-every 1) lands as model version 1.
  {
    run('stage', 'label', '--in', 'plans=rover-plans.rec', '-o', 'oracle.rec', '-p', 'labeler=rover-oracle', '-p', 'threads=1');
    run('stage', 'featurize', '--in', 'plans=oracle.rec', '-o', 'features.rec', '-p', 'templates=paper', '-p', 'threads=1');
    run('stage', 'train', '--in', 'sequences=features.rec', '-o', 'model.rec');
    const s = await serve(['--plans', 'rover-plans.rec', '--labels', 'active.jsonl', '--model', 'model.rec',
      '--order', 'uncertainty', '--retrain-every', '1', '--port', '0']);
    const fredContext = await browser.createBrowserContext();
    const pa = await joinedPage(s, 'erin'), pb = await joinedPage(s, 'fred', fredContext);
    const titleOf = (p) => p.$eval('#plan-title', (e) => e.textContent);
    const [ta, tb] = [await titleOf(pa), await titleOf(pb)];
    check(ta.startsWith('Plan 1 · uncertainty order — ') && tb.startsWith('Plan 1 · uncertainty order — '), 'titles: ' + ta + ' / ' + tb);
    const idOf = (t) => t.split(' — ')[1].split(' (')[0];
    check(idOf(ta) !== idOf(tb), 'two annotators at once got the same plan ' + idOf(ta));
    check((await pa.$eval('#progress', (e) => e.textContent)).includes('plan 1 · uncertainty order'), 'progress names the order');
    const n = Number(/(\d+) actions/.exec(ta)[1]);
    for (let i = 0; i <= n; ++i) {
      if (i > 0) await pa.keyboard.press('1');
      await pa.keyboard.press('0');
      await pa.waitForFunction((k) => document.getElementById('status').textContent.startsWith('saved step ' + k), {}, i);
    }
    await pa.keyboard.press('Enter');  // finish
    await pa.waitForSelector('#explanation:not([hidden])');
    await pa.keyboard.press('Enter');  // no plan left for erin: the summary
    await pa.waitForSelector('#summary:not([hidden])');
    const rows = await pa.$$eval('#summary tbody tr', (trs) => trs.length);
    check(rows === 1, 'erin\'s summary lists the one plan given to her, not ' + rows);
    const journalLines = () => fs.readFileSync(path.join(work, 'active.jsonl.journal'), 'utf8').trim().split('\n').map((l) => JSON.parse(l));
    const assigns = journalLines().filter((e) => e.event === 'assign');
    check(assigns.length === 2 && assigns.every((e) => e.order === 'uncertainty' && e.strategy === 'entropy' && e.model_version === 0 && typeof e.score === 'number'),
      'assign lines: ' + JSON.stringify(assigns));
    let model = null;
    for (let k = 0; k < 100 && !model; ++k) {
      model = journalLines().find((e) => e.event === 'model');
      if (!model) await new Promise((r) => setTimeout(r, 100));
    }
    check(model && model.version === 1 && model.sequences === 1, 'a retraining from erin\'s labels: ' + JSON.stringify(model));
    await pa.close();
    await fredContext.close();
    await kill9(s);
  }

  // Screenshots of the blocks and the generic views (a person must be able to label from them).
  async function screenshotOf(args, file, steps) {
    const s = await serve([...args, '--labels', file + '.jsonl', '--port', '0']);
    const p = await joinedPage(s, 'bob');
    for (let i = 0; i < steps; ++i) {
      if (i > 0) await p.keyboard.press('1');
      await p.keyboard.press('1');
      await p.waitForFunction((k) => document.getElementById('status').textContent.startsWith('saved step ' + k), {}, i);
    }
    await p.screenshot({ path: path.join(artifacts, file + '.png') });
    await p.close();
    await kill9(s);
  }
  await screenshotOf(['--plans', 'blocks-plans.rec'], 'blocks-view', 2);

  // Labels as sets (a tasks file's `labels: sets`): task keys toggle, Space confirms, 0 is ∅.
  fs.writeFileSync(path.join(work, 'sets.tasks'), 'task BUILD: on * *\ntask CLEAR: clear *\nlabels: sets\n');
  {
    const s = await serve(['--plans', 'blocks-plans.rec', '--tasks', 'sets.tasks', '--labels', 'sets.jsonl', '--port', '0']);
    const p = await joinedPage(s, 'dana');
    for (const key of ['1', '2', '2', '2', ' ']) await p.keyboard.press(key);  // next of a_0: {BUILD, CLEAR}
    await p.waitForFunction(() => document.getElementById('status').textContent.startsWith('saved step 0'));
    for (const key of ['2', ' ', '0']) await p.keyboard.press(key);  // a_1: current {CLEAR}, next ∅
    await p.waitForFunction(() => document.getElementById('status').textContent.startsWith('saved step 1'));
    const steps = await p.$$eval('#steps li', (items) => items.slice(0, 2).map((e) => e.textContent));
    check(steps[0].endsWith('[START → BUILD+CLEAR]') && steps[1].endsWith('[CLEAR → ∅]'), 'set labels shown as ' + JSON.stringify(steps));
    const journal = fs.readFileSync(path.join(work, 'sets.jsonl.journal'), 'utf8');
    check(/"next":\["BUILD","CLEAR"\]/.test(journal), 'the journal holds the set {BUILD, CLEAR}: ' + journal);
    await p.close();
    await kill9(s);
  }
  await screenshotOf(['--plans', 'blocks-plans.rec', '--view', 'generic'], 'generic-view', 2);

  // Load time of a plan of about 200 actions: navigation start to the scene drawn.
  const longPlan = JSON.parse(run('records', 'cat', 'long-plans.rec').trim().split('\n')[0]);
  const s = await serve(['--plans', 'long-plans.rec', '--labels', 'long.jsonl', '--port', '0']);
  const p = await browser.newPage();
  await p.goto(`http://127.0.0.1:${s.port}/`);
  await p.waitForSelector('#annotator-id', { visible: true });
  await p.type('#annotator-id', 'carol');
  await p.keyboard.press('Enter');
  await p.waitForSelector('#labeling:not([hidden])');
  const t0 = Date.now();
  await p.reload();
  await p.waitForFunction(() => document.querySelector('#scene svg') && document.getElementById('steps').children.length > 1);
  const loadMs = Date.now() - t0;
  const navigation = await p.evaluate(() => { const e = performance.getEntriesByType('navigation')[0]; return e ? Math.round(e.loadEventEnd) : -1; });
  console.log(`page load with a ${longPlan.actions.length}-action plan: ${loadMs} ms to the plan drawn (load event ${navigation} ms; issue 12 asks < 1000 ms, reported, not asserted)`);
  await kill9(s);
  console.log('screenshots: ' + ['rover-view', 'explanation-view', 'summary-view', 'blocks-view', 'generic-view'].map((f) => path.join(artifacts, f + '.png')).join(' '));
} catch (e) {
  fail(e.stack || String(e));
}
cleanup();
console.log('PASS');
process.exit(0);
