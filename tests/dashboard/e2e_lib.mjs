// Helpers of the dashboard's browser tests (e2e.mjs, e2e_serve.mjs): child processes with
// line-wise output, headless Chromium through playwright-core, named checks, bounded waits.
// Every wait has a deadline; nothing sleeps to settle.
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import path from 'node:path';
import readline from 'node:readline';

export const DEADLINE_MS = 15000;

/** Value of `--name VALUE` on the command line, or `fallback`. */
export function arg(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? process.argv[i + 1] : fallback;
}

/** A log kept in memory (written as an artifact at the end) and echoed to stdout. */
export function makeLog() {
  const lines = [];
  const note = (s) => {
    lines.push(s);
    console.log(s);
  };
  return { lines, note };
}

/** A child process with line-wise stdout and a way to wait for a line. */
export function startProcess(bin, args, name, note, options = {}) {
  const child = spawn(bin, args, { stdio: ['pipe', 'pipe', 'pipe'], ...options });
  const lines = [];
  const waiters = [];
  readline.createInterface({ input: child.stdout }).on('line', (l) => {
    lines.push(l);
    note(`[${name}] ${l}`);
    for (const w of [...waiters]) {
      if (w.re.test(l)) {
        waiters.splice(waiters.indexOf(w), 1);
        w.resolve(l.match(w.re));
      }
    }
  });
  readline.createInterface({ input: child.stderr }).on('line', (l) => note(`[${name} stderr] ${l}`));
  let gone = null; // why the process is gone, once it is
  const giveUp = (why) => {
    gone = why;
    for (const w of waiters.splice(0)) w.reject(new Error(`${name}: ${why} before printing a line matching ${w.re}`));
  };
  const exited = new Promise((resolve) => {
    child.on('exit', (code, sig) => resolve(code ?? sig));
    child.on('error', () => resolve('not started'));
  });
  // The process is gone once it exited and its stdout is drained (lines may follow the exit).
  let exitText = null;
  let drained = false;
  child.stdout.on('close', () => {
    drained = true;
    if (exitText) giveUp(exitText);
  });
  child.on('exit', (code, sig) => {
    note(`[${name}] exited ${code ?? sig}`);
    exitText = `exited (${code ?? sig})`;
    if (drained) giveUp(exitText);
  });
  child.on('error', (e) => {
    note(`[${name}] cannot start: ${e.message}`);
    giveUp(`could not start (${e.message})`);
  });
  return {
    child,
    lines,
    exited,
    send: (l) => child.stdin.write(l + '\n'),
    /** Resolves with the match of the first line (already seen or future) matching `re`. */
    waitLine(re, ms = DEADLINE_MS, { fromIndex = 0 } = {}) {
      const hit = lines.slice(fromIndex).find((l) => re.test(l));
      if (hit) return Promise.resolve(hit.match(re));
      if (gone) return Promise.reject(new Error(`${name}: ${gone} before printing a line matching ${re}`));
      return new Promise((resolve, reject) => {
        const w = { re, resolve, reject };
        waiters.push(w);
        setTimeout(() => {
          if (waiters.includes(w)) {
            waiters.splice(waiters.indexOf(w), 1);
            reject(new Error(`${name}: no line matching ${re} within ${ms} ms`));
          }
        }, ms);
      });
    },
    /** SIGTERM (or `signal`), SIGKILL after `graceMs`; resolves when the process is gone. */
    async stop(signal = 'SIGTERM', graceMs = 5000) {
      if (child.exitCode !== null || child.signalCode !== null) return exited;
      const t = setTimeout(() => child.kill('SIGKILL'), graceMs);
      child.kill(signal);
      const r = await exited;
      clearTimeout(t);
      return r;
    },
  };
}

/** Headless Chromium as the issue asks for it; `nodeModules` holds playwright-core. */
export async function launchBrowser(nodeModules, chromiumPath) {
  const require = createRequire(path.join(path.resolve(nodeModules), 'noop.js'));
  const { chromium } = require('playwright-core');
  return chromium.launch({
    executablePath: chromiumPath,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking'],
  });
}

/** Named checks: a failing check is recorded and the run goes on with the next one. */
export function makeChecks(note) {
  const results = [];
  return {
    results,
    async check(name, fn) {
      try {
        await fn();
        results.push([name, true]);
        note(`PASS ${name}`);
      } catch (e) {
        results.push([name, false]);
        note(`FAIL ${name}: ${e.message.split('\n')[0]}`);
      }
    },
    fail(name, e) {
      results.push([name, false]);
      note(`FAIL ${name}: ${e.message}`);
    },
    /** Prints the summary; the exit code for the process. */
    summary() {
      const failed = results.filter(([, ok]) => !ok).length;
      console.log(`${results.length - failed} passed, ${failed} failed`);
      return failed || results.length === 0 ? 1 : 0;
    },
  };
}

/** page.waitForFunction polling every 50 ms with a deadline. */
export function waiter(page) {
  return (fn, a, ms = DEADLINE_MS) => page.waitForFunction(fn, a, { timeout: ms, polling: 50 });
}
