// End-to-end test of the dashboard page in headless Chromium (playwright-core), against a cell
// process that serves the dashboard: by default the test feeder (krcell_dashboard_feeder, model
// fed directly); with --dds-feeder and --dashboard the real `krcell dashboard` process reads a
// simulated cell over DDS.
//
// node e2e.mjs --feeder BIN --web-root DIR --node-modules DIR --chromium /usr/bin/chromium
//              --artifacts DIR [--dashboard BIN --dds-feeder BIN --program-file DEMO.src]
//
// Every wait has a deadline; nothing sleeps to settle. Prints "N passed, N failed".
import { mkdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { arg, DEADLINE_MS, launchBrowser, makeChecks, makeLog, startProcess, waiter } from './e2e_lib.mjs';

const feederBin = arg('feeder');
const webRoot = arg('web-root');
const nodeModules = arg('node-modules');
const chromiumPath = arg('chromium', '/usr/bin/chromium');
const artifacts = arg('artifacts', '.');
const dashboardBin = arg('dashboard');
const ddsFeederBin = arg('dds-feeder');
const programFile = arg('program-file');
const viaDds = !!(dashboardBin && ddsFeederBin);
const readOnly = process.argv.includes('--read-only');
// A domain of its own per run, so parallel test runs and other cells do not mix.
const domain = String(100 + (process.pid % 100));
mkdirSync(artifacts, { recursive: true });

const { lines: log, note } = makeLog();
const { results, check, summary } = makeChecks(note);

// ------------------------------------------------------------------ processes

let cell; // the process that takes the scripted inputs
let dash; // the process that serves the page
let url;
if (viaDds) {
  // The feeder publishes the program text on the program topic (contract D): no --programs.
  cell = startProcess(ddsFeederBin, ['--domain', domain, '--localhost-only', '--program-file', programFile], 'dds-feeder', note);
  await cell.waitLine(/^publishing/);
  dash = startProcess(
    dashboardBin,
    ['--port', '0', '--address', '127.0.0.1', '--web-root', webRoot, '--domain', domain, '--localhost-only'],
    'dashboard',
    note,
  );
  const m = await dash.waitLine(/^krcell dashboard: (http:\/\/\S+)/);
  url = m[1];
} else {
  cell = startProcess(feederBin, ['--web-root', webRoot, ...(readOnly ? ['--read-only'] : [])], 'feeder', note);
  dash = cell;
  const m = await cell.waitLine(/^listening (http:\/\/\S+)/);
  url = m[1];
}

// ------------------------------------------------------------------ browser

const browser = await launchBrowser(nodeModules, chromiumPath);
const page = await browser.newPage({ viewport: { width: 1500, height: 1100 } });
const pageErrors = [];
page.on('pageerror', (e) => {
  pageErrors.push(e.message);
  note(`[page error] ${e.message}`);
});
page.on('console', (m) => {
  if (m.type() === 'error' || m.type() === 'warning') note(`[page ${m.type()}] ${m.text()}`);
});

const waitFor = waiter(page);
const mainRunLine = () =>
  page.evaluate(() => {
    const el = document.querySelector('#program .main-run');
    return el ? { line: el.dataset.line || null, fold: el.dataset.foldLine || null, pointer: el.dataset.pointerLine } : null;
  });

async function readOnlyChecks() {
  await check('a monitor dashboard shows the cell and greys out every control', async () => {
    await waitFor(() => document.querySelector('#cell-list li[data-robot="demo/R1"].online'));
    await waitFor(() => document.getElementById('identity').dataset.operator === 'false');
    cell.send('msg 8 Drives off');
    await waitFor(() => document.querySelector('#messages .msg[data-id="8"] button.ack'));
    const enabled = await page.evaluate(() =>
      [...document.querySelectorAll('#control-panel button, #control-panel input, #messages button')]
        .filter((b) => !b.disabled)
        .map((b) => b.id || b.className),
    );
    if (enabled.length) throw new Error(`enabled controls: ${enabled.join(', ')}`);
    const why = await page.evaluate(() => document.getElementById('control-why').textContent);
    if (!why.includes('no operator permission')) throw new Error(`reason shown: '${why}'`);
  });
  await check('a command forced over the WebSocket is refused and never reaches the cell', async () => {
    await page.evaluate(() =>
      window.krcell.ws.send(JSON.stringify({ type: 'command', id: 99, cell: 'demo', robot: 'R1', command: 'ack', args: { message: 8 } })),
    );
    await waitFor(() => document.getElementById('reply').dataset.code === '4001');
    if (cell.lines.some((l) => l.startsWith('command '))) throw new Error('the command reached the cell');
  });
}

try {
  await page.goto(url, { timeout: DEADLINE_MS });
  if (readOnly) await readOnlyChecks();
  else await fullChecks();
  await page.screenshot({ path: path.join(artifacts, 'dashboard.png'), fullPage: true });
  note(`screenshot: ${path.join(artifacts, 'dashboard.png')}`);
} catch (e) {
  results.push(['test run', false]);
  note(`FAIL test run: ${e.message}`);
} finally {
  await browser.close();
  await stopAll();
  writeFileSync(path.join(artifacts, 'e2e.log'), log.join('\n') + '\n');
}

async function fullChecks() {
  await check('page shows the cell', async () => {
    await waitFor(() => document.querySelector('#cell-list li[data-robot="demo/R1"].online'));
    await waitFor(() => document.getElementById('conn').textContent === 'connected');
  });

  await check('robot view is drawn (3D or 2D fallback)', async () => {
    await waitFor(() => ['webgl', '2d'].includes(document.body.dataset.view));
    note(`view: ${await page.evaluate(() => document.body.dataset.view)}`);
  });

  await check('plugin and device health, validity and the calibrated base show', async () => {
    await waitFor(() => document.querySelector('#plugins .plugin[data-plugin="can0"]')?.textContent.includes('lost'));
    await waitFor(() => document.querySelector('#calibration .calib[data-base="1"]')?.textContent.includes('801.2'));
    await waitFor(() => document.querySelector('#validity tbody')?.textContent.includes('INVALID'));
  });

  await check('axis values change', async () => {
    await waitFor(() => document.getElementById('pose').dataset.a1 !== undefined);
    const first = await page.evaluate(() => document.getElementById('pose').dataset.a1);
    await waitFor((v) => document.getElementById('pose').dataset.a1 !== v, first);
  });

  if (viaDds) {
    await check('the program text comes from the cell over DDS (program topic)', async () => {
      await waitFor(() => window.krcell.robots.get('demo/R1')?.topics.program?.origin === 'dds');
      await waitFor(() => document.querySelector('#program .fold-head[data-fold-line="7"]'));
    });
  }

  await check('main-run pointer moves to the expected lines', async () => {
    for (const line of [12, 14, 16]) {
      cell.send(`line ${line}`);
      await waitFor((l) => {
        const el = document.querySelector('#program .main-run');
        return el && el.dataset.line === String(l);
      }, line);
      const adv = await page.evaluate(() => document.querySelector('#program .advance-run')?.dataset.line);
      if (adv !== String(line + 2)) throw new Error(`advance-run pointer at ${adv}, expected ${line + 2}`);
    }
    // Line 9 lies in the closed FOLD "PTP HOME" (lines 7-10): the fold header carries the pointer.
    cell.send('line 9');
    await waitFor(() => {
      const el = document.querySelector('#program .main-run');
      return el && el.dataset.foldLine === '7' && el.dataset.pointerLine === '9';
    });
    const name = await page.evaluate(() => document.querySelector('#program .fold-head[data-fold-line="7"]').textContent);
    if (!name.includes('PTP HOME')) throw new Error(`fold header reads '${name}'`);
    // Opening the fold moves the mark onto the line itself.
    await page.click('#program .fold-head[data-fold-line="7"]');
    await waitFor(() => document.querySelector('#program .main-run')?.dataset.line === '9');
  });

  await check('an output flip shows', async () => {
    cell.send('out 5 1');
    await waitFor(() => document.getElementById('out-5')?.dataset.value === '1');
    cell.send('out 5 0');
    await waitFor(() => document.getElementById('out-5')?.dataset.value === '0');
  });

  await check('acknowledging a message over the page clears it in the cell', async () => {
    cell.send('msg 7 Safety fence open');
    await waitFor(() => document.querySelector('#messages .msg[data-id="7"] button.ack:not([disabled])'));
    await page.click('#messages .msg[data-id="7"] button.ack');
    await cell.waitLine(/^acked 7$/);
    await waitFor(() => !document.querySelector('#messages .msg[data-id="7"]'));
    await waitFor(() => document.getElementById('reply').dataset.code === '0');
  });

  if (viaDds) {
    await check('dialog soft keys show as buttons and the answer reaches the cell', async () => {
      cell.send('dlg 11 Which side?|Left||Right');
      await waitFor(() => document.querySelectorAll('#messages .msg[data-id="11"] button.softkey:not([disabled])').length === 2);
      const labels = await page.evaluate(() =>
        [...document.querySelectorAll('#messages .msg[data-id="11"] button.softkey')].map((b) => `${b.dataset.key}=${b.textContent}`),
      );
      if (labels.join(',') !== '1=Left,3=Right') throw new Error(`soft keys shown: ${labels.join(',')}`);
      await page.click('#messages .msg[data-id="11"] button.softkey[data-key="3"]');
      await cell.waitLine(/^answered 11 3$/);
      await waitFor(() => !document.querySelector('#messages .msg[data-id="11"]'));
      await waitFor(() => {
        const r = document.getElementById('reply');
        return r.dataset.code === '0' && r.textContent.startsWith('answer 11:');
      });
    });
  }

  await check('start is greyed out outside #EX', async () => {
    cell.send('mode T1');
    await waitFor(() => document.getElementById('status-line').dataset.mode === 'T1');
    const disabled = await page.evaluate(() => document.getElementById('btn-start').disabled);
    if (!disabled) throw new Error('start enabled in T1');
    cell.send('mode EX');
    await waitFor(() => document.getElementById('status-line').dataset.mode === 'EX');
  });

  await check('cell gone and back without reload', async () => {
    cell.send('offline');
    await waitFor(() => document.querySelector('#cell-list li[data-robot="demo/R1"].offline'));
    const disabled = await page.evaluate(() => document.getElementById('btn-stop').disabled);
    if (!disabled) throw new Error('stop enabled while the cell is offline');
    cell.send('online');
    await waitFor(() => document.querySelector('#cell-list li[data-robot="demo/R1"].online'), undefined, viaDds ? 30000 : DEADLINE_MS);
  });

  await check('no script errors on the page', async () => {
    if (pageErrors.length) throw new Error(pageErrors.join('; '));
  });
}

async function stopAll() {
  cell.send('quit');
  cell.child.stdin.end();
  const stopProc = (p) =>
    new Promise((resolve) => {
      if (p.child.exitCode !== null) return resolve();
      const t = setTimeout(() => p.child.kill('SIGKILL'), 5000);
      p.child.on('exit', () => {
        clearTimeout(t);
        resolve();
      });
      if (p !== cell) p.child.kill('SIGTERM');
    });
  await stopProc(cell);
  if (dash !== cell) await stopProc(dash);
}

process.exit(summary());
