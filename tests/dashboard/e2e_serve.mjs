// End-to-end test of the dashboard against the REAL cell: `krcell serve` runs the KRL program
// tests/dashboard/cell/R1/Program/DASH.SRC in real time (83 Hz state over DDS), the real
// `krcell dashboard` process reads it over DDS, and headless Chromium (playwright-core) looks at
// the page. A probe subscriber (krcell_dashboard_probe) reads the cell's message window over DDS
// on its own, so an acknowledgement given on the page is verified on the cell side.
//
// node e2e_serve.mjs --krcell BIN --probe BIN --cell-dir tests/dashboard/cell --web-root DIR
//                    --node-modules DIR --chromium /usr/bin/chromium --artifacts DIR
//
// The cell folder is copied to a temporary directory (the cell's data-list persistence writes
// there, never into the source tree) with a DDS domain of its own. Checks: the page shows the
// cell; the program text arrives over DDS with its FOLDs closed and named; the acknowledgement
// message is acknowledged on the page and disappears in the cell; the dialog's soft keys show as
// buttons and the answer reaches the program (it switches $OUT[6]); the axis values change; the
// main-run pointer follows the motions P1 -> P2 -> P1 (P1 inside a closed FOLD, whose header
// carries it, and on the line itself once the FOLD is opened) with the advance-run pointer
// ahead; an output flips; a screenshot; the cell killed (SIGKILL) shows offline without a reload
// and live again when it is started again; no script errors. Every wait has a deadline.
import { cpSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { arg, DEADLINE_MS, launchBrowser, makeChecks, makeLog, startProcess, waiter } from './e2e_lib.mjs';

const krcellBin = arg('krcell');
const probeBin = arg('probe');
const cellDir = arg('cell-dir');
const webRoot = arg('web-root');
const nodeModules = arg('node-modules');
const chromiumPath = arg('chromium', '/usr/bin/chromium');
const artifacts = arg('artifacts', '.');
for (const [name, v] of Object.entries({ krcellBin, probeBin, cellDir, webRoot, nodeModules })) {
  if (!v) {
    console.error(`e2e_serve.mjs: missing option for ${name}`);
    process.exit(2);
  }
}
// A domain of its own (200..229: the other dashboard tests use 20..199).
const domain = String(200 + (process.pid % 30));
const CELL = 'dashtest';
const ROBOT = 'R1';
const KEY = `${CELL}/${ROBOT}`;
mkdirSync(artifacts, { recursive: true });

const { lines: log, note } = makeLog();
const { check, fail, summary } = makeChecks(note);

// ------------------------------------------------------------------ the cell

const tmp = mkdtempSync(path.join(os.tmpdir(), 'krcell-dash-e2e-'));
cpSync(cellDir, tmp, { recursive: true });
const configPath = path.join(tmp, 'dashtest.yaml');
const yaml = readFileSync(configPath, 'utf8');
const withDomain = yaml.replace(/^(\s*domain:\s*)0\b/m, `$1${domain}`);
if (withDomain === yaml) throw new Error(`${configPath}: no 'domain: 0' to replace`);
writeFileSync(configPath, withDomain);

// Lines of the program by their markers "; @name".
const srcLines = readFileSync(path.join(tmp, 'R1', 'Program', 'DASH.SRC'), 'utf8').split(/\r?\n/);
const at = {};
srcLines.forEach((l, i) => {
  const m = l.match(/; @(\w+)\s*$/);
  if (m) at[m[1]] = i + 1;
});
at.foldP1 = srcLines.findIndex((l) => l.startsWith(';FOLD PTP P1')) + 1;
for (const k of ['ackloop', 'ackend', 'dlgloop', 'dlgend', 'p1', 'w1', 'p2', 'foldP1']) {
  if (!at[k]) throw new Error(`DASH.SRC: marker ${k} not found`);
}
note(`program lines: ${JSON.stringify(at)}; domain ${domain}; cell copy in ${tmp}`);

const serveArgs = ['serve', '--config', configPath, '--start', '--mode', 'EX'];
let serve = startProcess(krcellBin, serveArgs, 'serve', note);
let probe = null;
let dash = null;
let browser = null;

async function startCell() {
  await serve.waitLine(new RegExp(`on DDS as krcell/${CELL}/${ROBOT}/`), 30000);
}

try {
  await startCell();
  probe = startProcess(probeBin, ['--cell', CELL, '--robot', ROBOT, '--domain', domain, '--localhost-only'], 'probe', note);
  await probe.waitLine(/^probing /);
  dash = startProcess(
    krcellBin,
    ['dashboard', '--port', '0', '--address', '127.0.0.1', '--web-root', webRoot, '--domain', domain, '--localhost-only'],
    'dashboard',
    note,
  );
  const url = (await dash.waitLine(/^krcell dashboard: (http:\/\/\S+)/))[1];

  browser = await launchBrowser(nodeModules, chromiumPath);
  const page = await browser.newPage({ viewport: { width: 1500, height: 1200 } });
  const pageErrors = [];
  page.on('pageerror', (e) => {
    pageErrors.push(e.message);
    note(`[page error] ${e.message}`);
  });
  page.on('console', (m) => {
    if (m.type() === 'error' || m.type() === 'warning') note(`[page ${m.type()}] ${m.text()}`);
  });
  const waitFor = waiter(page);
  // Page function: the main-run pointer is on a line in [first, last].
  const pointerWithin = ([first, last]) => {
    const l = Number(document.querySelector('#program .main-run')?.dataset.pointerLine);
    return l >= first && l <= last;
  };
  await page.goto(url, { timeout: DEADLINE_MS });
  // Set once: a reload of the page would lose it.
  await page.evaluate(() => (window.__loadMark = Math.random()));
  const loadMark = await page.evaluate(() => window.__loadMark);

  await check('page shows the real cell running in #EX', async () => {
    await waitFor((k) => document.querySelector(`#cell-list li[data-robot="${k}"].online`), KEY, 30000);
    await waitFor(() => document.getElementById('status-line').dataset.mode === 'EX');
    await waitFor((k) => window.krcell.robots.get(k)?.topics.state?.program_state === 'running', KEY);
  });

  await check('program text from the cell over DDS, FOLDs closed with their names', async () => {
    await waitFor((k) => window.krcell.robots.get(k)?.topics.program?.origin === 'dds', KEY);
    const names = await page.evaluate(() =>
      [...document.querySelectorAll('#program .fold')].map((f) => ({
        line: Number(f.dataset.line),
        name: f.querySelector(':scope > .fold-head .code').textContent,
        open: f.classList.contains('open'),
        bodyShown: getComputedStyle(f.querySelector(':scope > .fold-body')).display !== 'none',
      })),
    );
    const p1 = names.find((f) => f.line === at.foldP1);
    if (!p1 || p1.name !== 'PTP P1 Vel=100 % PDAT1') throw new Error(`fold at ${at.foldP1}: ${JSON.stringify(p1)}`);
    if (!names.some((f) => f.name === 'DECLARATION')) throw new Error(`folds: ${JSON.stringify(names)}`);
    if (names.some((f) => f.open || f.bodyShown)) throw new Error('a FOLD is open at the start');
    const modules = await page.evaluate((k) => window.krcell.robots.get(k).topics.program.modules.map((m) => m.name), KEY);
    note(`program modules from the cell: ${modules.join(', ')}`);
    if (!modules.some((m) => m.toUpperCase() === 'DASH')) throw new Error(`modules: ${modules.join(', ')}`);
  });

  await check('acknowledging the message on the page clears it in the cell', async () => {
    await waitFor(() =>
      [...document.querySelectorAll('#messages .msg.kind-ack')].some(
        (li) => li.textContent.includes('Fence door open') && li.querySelector('button.ack:not([disabled])'),
      ),
    );
    const id = await page.evaluate(
      () => [...document.querySelectorAll('#messages .msg.kind-ack')].find((li) => li.textContent.includes('Fence door open')).dataset.id,
    );
    await probe.waitLine(new RegExp(`^messages seq=\\d+ .*\\b${id}:ack\\b`));
    // The program waits for the acknowledgement (main run in its WHILE loop).
    await waitFor(pointerWithin, [at.ackloop, at.ackend]);
    const from = probe.lines.length;
    await page.click(`#messages .msg[data-id="${id}"] button.ack`);
    await probe.waitLine(new RegExp(`^messages seq=\\d+((?! ${id}:).)*$`), DEADLINE_MS, { fromIndex: from });
    await waitFor((i) => {
      const r = document.getElementById('reply');
      return r.dataset.code === '0' && r.textContent.startsWith(`acknowledge ${i}:`);
    }, id);
    await waitFor((i) => !document.querySelector(`#messages .msg[data-id="${i}"]`), id);
  });

  await check('dialog soft keys show as buttons and the answer reaches the program', async () => {
    await waitFor(
      (f) => {
        const li = [...document.querySelectorAll('#messages .msg.kind-dialog')].find((x) => x.textContent.includes(f));
        return li && li.querySelectorAll('button.softkey:not([disabled])').length === 2;
      },
      'Which side?',
    );
    const { id, labels } = await page.evaluate(() => {
      const li = [...document.querySelectorAll('#messages .msg.kind-dialog')].find((x) => x.textContent.includes('Which side?'));
      return { id: li.dataset.id, labels: [...li.querySelectorAll('button.softkey')].map((b) => `${b.dataset.key}=${b.textContent}`).join(',') };
    });
    if (labels !== '1=Left,2=Right') throw new Error(`soft keys shown: ${labels}`);
    await probe.waitLine(new RegExp(`^messages seq=\\d+ .*\\b${id}:dialog:keys=Left/Right\\b`));
    await waitFor(pointerWithin, [at.dlgloop, at.dlgend]);
    const from = probe.lines.length;
    await page.click(`#messages .msg[data-id="${id}"] button.softkey[data-key="2"]`);
    await probe.waitLine(new RegExp(`^messages seq=\\d+((?! ${id}:).)*$`), DEADLINE_MS, { fromIndex: from });
    await waitFor((i) => {
      const r = document.getElementById('reply');
      return r.dataset.code === '0' && r.textContent.startsWith(`answer ${i}:`);
    }, id);
    // The program read answer 2 with EXISTS_KRLDLG and switched $OUT[6] on.
    await waitFor(() => document.getElementById('out-6')?.dataset.value === '1');
  });

  await check('axis values change', async () => {
    await waitFor(() => document.getElementById('pose').dataset.a1 !== undefined);
    const first = await page.evaluate(() => document.getElementById('pose').dataset.a1);
    await waitFor((v) => Math.abs(Number(document.getElementById('pose').dataset.a1) - Number(v)) > 1, first);
  });

  // Records what the program panel marks, every 20 ms, from now on.
  await page.evaluate(() => {
    window.__seen = [];
    setInterval(() => {
      const m = document.querySelector('#program .main-run');
      const a = document.querySelector('#program .advance-run');
      if (!m) return;
      const entry = `${m.dataset.line || 'fold' + m.dataset.foldLine}@${m.dataset.pointerLine}|${a ? a.dataset.line || 'fold' + a.dataset.foldLine : '-'}`;
      if (window.__seen[window.__seen.length - 1] !== entry) window.__seen.push(entry);
    }, 20);
  });

  await check('main-run pointer moves to the expected lines, advance-run pointer ahead', async () => {
    // The main-run pointer follows the motions: P1 (inside the closed FOLD "PTP P1 ...": its
    // header carries the pointer), then P2, then P1 again (the LOOP goes round).
    const p1 = `fold${at.foldP1}@${at.p1}`;
    const p2 = `${at.p2}@${at.p2}`;
    const cycle = (seen, [a, b]) => {
      const mains = seen.map((e) => e.split('|')[0]);
      const i = mains.indexOf(a);
      const j = i < 0 ? -1 : mains.indexOf(b, i + 1);
      return j >= 0 && mains.indexOf(a, j + 1) > j;
    };
    const seenNow = () => page.evaluate(() => window.__seen.slice(-30));
    try {
      await waitFor(`(${cycle.toString()})(window.__seen, ${JSON.stringify([p1, p2])})`, undefined, 30000);
    } catch (e) {
      throw new Error(`seen ${JSON.stringify(await seenNow())}; want ${p1} -> ${p2} -> ${p1}`);
    }
    // While the main run moves to P1 the advance run has gone on to the WAIT after it (a WAIT
    // stops the advance run): its pointer is on a later line, at most that WAIT.
    const ahead = await page.evaluate(
      ([main, after, upto]) =>
        window.__seen.some((e) => {
          const [m, adv] = e.split('|');
          return m === main && Number(adv) > after && Number(adv) <= upto;
        }),
      [p1, at.p1, at.w1],
    );
    if (!ahead) throw new Error(`no advance-run pointer ahead of line ${at.p1}: ${JSON.stringify(await seenNow())}`);
    // Opening the FOLD shows the pointer on the motion line itself.
    await page.click(`#program .fold-head[data-fold-line="${at.foldP1}"]`);
    await waitFor((l) => document.querySelector('#program .main-run')?.dataset.line === String(l), at.p1, 30000);
  });

  await check('an output flip shows', async () => {
    await waitFor(() => document.getElementById('out-5')?.dataset.value === '1', undefined, 20000);
    await waitFor(() => document.getElementById('out-5')?.dataset.value === '0', undefined, 20000);
    await waitFor(() => document.getElementById('out-5')?.dataset.value === '1', undefined, 20000);
  });

  await check('the program ran without a runtime error', async () => {
    const bad = serve.lines.filter((l) => /\] program \S+ error/.test(l));
    if (bad.length) throw new Error(bad.join('; '));
  });

  const shot = path.join(artifacts, 'dashboard-serve.png');
  await page.screenshot({ path: shot, fullPage: true });
  note(`screenshot: ${shot}`);

  await check('a killed cell shows offline without a reload, and live again when restarted', async () => {
    const before = await page.evaluate((k) => window.krcell.robots.get(k).topics.state.robot_time_s, KEY);
    serve.child.kill('SIGKILL');
    await serve.exited;
    await waitFor((k) => document.querySelector(`#cell-list li[data-robot="${k}"].offline`), KEY, DEADLINE_MS);
    await waitFor(() => document.getElementById('robot').classList.contains('stale'));
    const stopDisabled = await page.evaluate(() => document.getElementById('btn-stop').disabled);
    if (!stopDisabled) throw new Error('Stop enabled while the cell is offline');
    await page.screenshot({ path: path.join(artifacts, 'dashboard-serve-offline.png'), fullPage: true });
    serve = startProcess(krcellBin, serveArgs, 'serve (again)', note);
    await startCell();
    await waitFor((k) => document.querySelector(`#cell-list li[data-robot="${k}"].online`), KEY, 30000);
    // Fresh data from the new process: its robot time starts again from 0.
    await waitFor(
      ([k, t]) => {
        const s = window.krcell.robots.get(k)?.topics.state;
        return s && s.robot_time_s < t && s.program_state === 'running';
      },
      [KEY, before],
      30000,
    );
    await waitFor(() => !document.getElementById('robot').classList.contains('stale'));
    await waitFor(() => [...document.querySelectorAll('#messages .msg.kind-ack')].some((li) => li.textContent.includes('Fence door open')));
    const mark = await page.evaluate(() => window.__loadMark);
    if (mark !== loadMark) throw new Error('the page was reloaded');
  });

  await check('no script errors on the page', async () => {
    if (pageErrors.length) throw new Error(pageErrors.join('; '));
  });
} catch (e) {
  fail('test run', e);
} finally {
  if (browser) await browser.close();
  if (dash) await dash.stop();
  await serve.stop();
  if (probe) {
    probe.child.stdin.end();
    await probe.stop('SIGTERM', 3000);
  }
  writeFileSync(path.join(artifacts, 'e2e-serve.log'), log.join('\n') + '\n');
  rmSync(tmp, { recursive: true, force: true });
}

process.exit(summary());
