// krcell dashboard page: one WebSocket to the dashboard process, a store of the latest document
// per cell/robot/topic, and the panels of the selected robot. Data layout: docs/dashboard.md.
import { ProgramView } from './program.js';
import { StripChart } from './plot.js';
import { RobotView2D } from './robot2d.js';

const $ = (id) => document.getElementById(id);
const AXES = ['A1', 'A2', 'A3', 'A4', 'A5', 'A6'];
const BITS_SHOWN = 64;
const ANALOG_SHOWN = 8;

const store = {
  hello: null,
  robots: new Map(), // "cell/robot" -> {cell, robot, online, topics: {}, axes, speed}
  selected: null,
  connected: false,
};
window.krcell = store; // for tests and the browser console

const programView = new ProgramView($('program'));
let view = null;
let viewModelKey = null;
let nextId = 1;
const pending = new Map(); // command id -> description

async function createView() {
  const host = $('view3d');
  const probe = document.createElement('canvas');
  const gl = probe.getContext('webgl2') || probe.getContext('webgl');
  if (gl) {
    try {
      const { RobotView3D } = await import('./robot3d.js');
      view = new RobotView3D(host);
    } catch (e) {
      console.warn('3D view unavailable, using the 2D view:', e);
      host.textContent = '';
      view = null;
    }
  }
  if (!view) view = new RobotView2D(host);
  $('view-kind').textContent = view.kind === 'webgl' ? '(3D)' : '(2D: no WebGL in this browser)';
  document.body.dataset.view = view.kind;
  viewModelKey = null;
  if (store.selected) renderRobot(store.robots.get(store.selected), null);
}

// ---------------------------------------------------------------- connection

let backoff = 500;
function connect() {
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  const params = new URLSearchParams(location.search);
  const rate = params.get('rate');
  const ws = new WebSocket(`${proto}//${location.host}/ws${rate ? `?rate=${encodeURIComponent(rate)}` : ''}`);
  store.ws = ws;
  ws.onopen = () => {
    backoff = 500;
    store.connected = true;
    setConn(true);
  };
  ws.onclose = () => {
    store.connected = false;
    setConn(false);
    for (const r of store.robots.values()) r.connLost = true;
    renderCells();
    updateControls();
    setTimeout(connect, backoff);
    backoff = Math.min(5000, backoff * 2);
  };
  ws.onmessage = (ev) => {
    let msg;
    try {
      msg = JSON.parse(ev.data);
    } catch (e) {
      console.error('bad message from the dashboard', e);
      return;
    }
    onMessage(msg);
  };
}

function setConn(ok) {
  const c = $('conn');
  c.textContent = ok ? 'connected' : 'disconnected';
  c.className = 'badge ' + (ok ? 'ok' : 'bad');
}

function onMessage(msg) {
  if (msg.type === 'hello') {
    store.hello = msg;
    const id = $('identity');
    id.textContent = `${msg.identity || 'dashboard'}: ${msg.operator ? 'operator' : 'monitor (read-only)'}`;
    id.dataset.operator = String(!!msg.operator);
    for (const r of store.robots.values()) r.connLost = false;
    updateControls();
    return;
  }
  if (msg.type === 'reply') {
    const what = pending.get(msg.id) || `command ${msg.id}`;
    pending.delete(msg.id);
    const el = $('reply');
    el.textContent = `${what}: ${msg.code === 0 ? 'ok' : 'refused (' + msg.code + ')'} ${msg.text || ''}`;
    el.className = msg.code === 0 ? 'ok' : 'bad';
    el.dataset.code = String(msg.code);
    return;
  }
  if (msg.type === 'batch') {
    const touched = new Map();
    for (const item of msg.items) {
      const key = `${item.cell}/${item.robot}`;
      let r = store.robots.get(key);
      if (item.type === 'presence' && item.removed) {
        store.robots.delete(key);
        if (store.selected === key) store.selected = null;
        continue;
      }
      if (!r) {
        r = {
          cell: item.cell,
          robot: item.robot,
          online: true,
          topics: {},
          axes: new StripChart($('plot-axes'), { labels: AXES, windowS: 10, unit: 'deg' }),
          speed: new StripChart($('plot-speed'), { labels: ['v'], windowS: 10, unit: 'm/s' }),
        };
        store.robots.set(key, r);
      }
      r.connLost = false;
      if (item.type === 'presence') {
        r.online = item.online;
      } else if (item.type === 'topic') {
        r.topics[item.topic] = item.data;
        if (item.topic === 'state') {
          const s = item.data;
          r.axes.push(s.robot_time_s, s.axes);
          r.speed.push(s.robot_time_s, [s.path_velocity_m_s]);
        }
      }
      if (!touched.has(key)) touched.set(key, new Set());
      touched.get(key).add(item.type === 'topic' ? item.topic : 'presence');
    }
    if (!store.selected && store.robots.size > 0) store.selected = store.robots.keys().next().value;
    renderCells();
    if (store.selected && touched.has(store.selected)) {
      renderRobot(store.robots.get(store.selected), touched.get(store.selected));
    }
    if (!store.selected) $('robot').hidden = true;
  }
}

// ---------------------------------------------------------------- rendering

function renderCells() {
  const ul = $('cell-list');
  const keys = [...store.robots.keys()].sort();
  $('empty').hidden = keys.length > 0;
  ul.textContent = '';
  for (const key of keys) {
    const r = store.robots.get(key);
    const li = document.createElement('li');
    li.dataset.robot = key;
    const online = r.online && !r.connLost;
    li.className = (online ? 'online' : 'offline') + (key === store.selected ? ' selected' : '');
    const s = r.topics.state;
    li.innerHTML = '';
    const title = document.createElement('b');
    title.textContent = `${r.cell} / ${r.robot}`;
    const sub = document.createElement('span');
    sub.className = 'sub status';
    sub.textContent = !online
      ? r.connLost ? 'dashboard disconnected' : 'cell offline'
      : s ? `${s.mode} · ${s.program_state}${s.program ? ' · ' + s.program : ''}` : 'online';
    li.append(title, sub);
    li.addEventListener('click', () => {
      store.selected = key;
      r.axes.dirty = true;
      r.speed.dirty = true;
      if (view) view.clearTrace();
      viewModelKey = null;
      renderCells();
      renderRobot(r, null);
    });
    ul.appendChild(li);
  }
}

const fmt = (v, d = 2) => (typeof v === 'number' && isFinite(v) ? v.toFixed(d) : '–');
const frameText = (f) => (f ? `X ${fmt(f.x, 1)} Y ${fmt(f.y, 1)} Z ${fmt(f.z, 1)} A ${fmt(f.a, 1)} B ${fmt(f.b, 1)} C ${fmt(f.c, 1)}` : '–');

/** changed: Set of topic names (and 'presence') or null for everything. */
function renderRobot(r, changed) {
  if (!r) return;
  const all = changed == null;
  const has = (t) => all || changed.has(t);
  $('robot').hidden = false;
  $('robot').classList.toggle('stale', !r.online || !!r.connLost);
  $('selected-title').textContent = `${r.cell} / ${r.robot}${r.online ? '' : ' (offline)'}`;
  const t = r.topics;
  if ((has('config') || has('state')) && t.config && t.config.opw && view) {
    const key = `${r.cell}/${r.robot}/${JSON.stringify(t.config.opw)}`;
    if (key !== viewModelKey) {
      view.setModel(t.config.opw);
      viewModelKey = key;
    }
  }
  if (has('state') && t.state) renderState(r, t.state);
  if (has('state') || has('program')) renderProgram(t.state, t.program);
  if (has('messages')) renderMessages(t.messages);
  if (has('io')) renderIo(t.io);
  if (has('plugins')) renderPlugins(t.plugins);
  if (has('calibration')) renderCalibration(t.calibration);
  if (has('datalists')) renderDatalists(t.datalists);
  updateControls();
}

function renderState(r, s) {
  const pose = $('pose');
  pose.textContent =
    AXES.map((a, i) => `${a} ${fmt(s.axes[i])}`).join('  ') +
    `\nTCP $WORLD ${frameText(s.tcp_world)}\nTCP $BASE  ${frameText(s.tcp_base)}` +
    `\n$TOOL[${s.tool_number}] ${frameText(s.tool)}\n$BASE[${s.base_number}] ${frameText(s.base)}`;
  for (let i = 0; i < 6; i++) pose.dataset[`a${i + 1}`] = String(s.axes[i]);
  const line = $('status-line');
  line.textContent = `mode ${s.mode}  program ${s.program || '–'} (${s.program_state})  override ${fmt(s.override_percent, 0)} %  v ${fmt(s.path_velocity_m_s, 3)} m/s  t ${fmt(s.robot_time_s, 2)} s${s.ack_pending ? '  ACK PENDING' : ''}`;
  line.dataset.mode = s.mode;
  if (document.activeElement !== $('ov')) {
    $('ov').value = String(Math.round(s.override_percent));
    $('ov-value').textContent = `${Math.round(s.override_percent)} %`;
  }
  if (view && r.topics.config && r.topics.config.opw) {
    const tcp = s.tcp_world ? [s.tcp_world.x, s.tcp_world.y, s.tcp_world.z] : null;
    view.setPose(s.axes, s.tool, s.base, tcp);
  }
}

function renderProgram(s, program) {
  const stack = $('call-stack');
  stack.textContent = '';
  if (!s) return;
  $('program-name').textContent = s.program ? `${s.program} (${s.program_state})` : '';
  for (const f of s.call_stack || []) {
    const li = document.createElement('li');
    li.textContent = `${f.routine}  ${f.module}:${f.line}`;
    stack.appendChild(li);
  }
  const module = (s.main_run && s.main_run.module) || s.program || null;
  let text = null;
  let why = null;
  if (program && program.modules && module) {
    const m = program.modules.find((x) => x.name.toUpperCase() === module.toUpperCase());
    if (m) text = m.text;
    else if (program.origin === 'dds') why = 'it is not a module of the program the cell published (a system module?)';
  }
  programView.setSource(module, text, why);
  programView.setPointers(s.main_run, s.advance_run);
}

function renderMessages(m) {
  const ul = $('messages');
  ul.textContent = '';
  if (!m) return;
  for (const msg of m.messages) {
    const li = document.createElement('li');
    li.className = `msg kind-${msg.kind}${msg.acknowledged ? ' acked' : ''}`;
    li.dataset.id = String(msg.id);
    const text = document.createElement('span');
    text.className = 'text';
    text.textContent = `${msg.number ? msg.number + ' ' : ''}${msg.text}`;
    const src = document.createElement('span');
    src.className = 'dim';
    src.textContent = msg.source || '';
    li.append(text, src);
    if (msg.kind === 'ack' && !msg.acknowledged) {
      const b = document.createElement('button');
      b.className = 'ack';
      b.textContent = 'Acknowledge';
      b.dataset.cmd = 'ack';
      b.addEventListener('click', () => sendCommand('ack', { message: msg.id }, `acknowledge ${msg.id}`));
      li.appendChild(b);
    }
    if (msg.kind === 'dialog' && !msg.acknowledged && Array.isArray(msg.softkeys)) {
      // Set_KrlDlg soft keys: key n is softkeys[n-1]; an empty text leaves that key out.
      const keys = document.createElement('span');
      keys.className = 'softkeys';
      msg.softkeys.forEach((label, i) => {
        if (!label) return;
        const b = document.createElement('button');
        b.className = 'softkey';
        b.textContent = label;
        b.dataset.cmd = 'answer';
        b.dataset.key = String(i + 1);
        b.addEventListener('click', () =>
          sendCommand('answer', { message: msg.id, key: i + 1 }, `answer ${msg.id}: ${label}`),
        );
        keys.appendChild(b);
      });
      li.appendChild(keys);
    }
    ul.appendChild(li);
  }
  if (m.messages.length === 0) ul.innerHTML = '<li class="dim">no messages</li>';
}

function bitsGrid(host, prefix, trueSet, count, invalid) {
  if (host.childElementCount !== count) {
    host.textContent = '';
    for (let i = 1; i <= count; i++) {
      const d = document.createElement('div');
      d.className = 'bit';
      d.id = `${prefix}-${i}`;
      d.title = `$${prefix.toUpperCase()}[${i}]`;
      host.appendChild(d);
    }
  }
  for (let i = 1; i <= count; i++) {
    const d = host.children[i - 1];
    const on = trueSet.has(i);
    d.classList.toggle('on', on);
    d.classList.toggle('invalid', invalid(i));
    d.dataset.value = on ? '1' : '0';
  }
}

function renderIo(io) {
  if (!io) return;
  const ranges = io.validity || [];
  const invalid = (kind) => (i) => ranges.some((r) => r.kind === kind && !r.valid && i >= r.first && i <= r.last);
  const ins = new Set(io.in_true || []);
  const outs = new Set(io.out_true || []);
  bitsGrid($('in-bits'), 'in', ins, Math.min(BITS_SHOWN, io.input_count || BITS_SHOWN), invalid('in'));
  bitsGrid($('out-bits'), 'out', outs, Math.min(BITS_SHOWN, io.output_count || BITS_SHOWN), invalid('out'));
  const more = (set, name) => [...set].filter((i) => i > BITS_SHOWN).map((i) => `${name}[${i}]`);
  const extra = [...more(ins, '$IN'), ...more(outs, '$OUT')];
  $('io-more').textContent = extra.length ? `also TRUE: ${extra.join(' ')}` : '';
  const analog = $('analog');
  analog.textContent = '';
  const bar = (name, v, ok) => {
    const l = document.createElement('span');
    l.textContent = name;
    const b = document.createElement('div');
    b.className = 'bar';
    const fill = document.createElement('span');
    const x = Math.max(-1, Math.min(1, v));
    fill.style.left = `${50 + Math.min(0, x) * 50}%`;
    fill.style.width = `${Math.abs(x) * 50}%`;
    if (!ok) fill.style.background = '#c62828';
    b.appendChild(fill);
    const val = document.createElement('span');
    val.textContent = fmt(v, 3);
    analog.append(l, b, val);
  };
  (io.analog_inputs || []).slice(0, ANALOG_SHOWN).forEach((v, i) => bar(`$ANIN[${i + 1}]`, v, !invalid('anin')(i + 1)));
  (io.analog_outputs || []).slice(0, ANALOG_SHOWN).forEach((v, i) => bar(`$ANOUT[${i + 1}]`, v, !invalid('anout')(i + 1)));
  const tbody = $('validity').querySelector('tbody');
  tbody.textContent = '';
  for (const r of ranges) {
    const tr = document.createElement('tr');
    tr.innerHTML = '<td></td><td></td><td></td>';
    tr.children[0].textContent = `${r.kind} ${r.first}-${r.last}`;
    tr.children[1].textContent = r.owner;
    tr.children[2].textContent = r.valid ? 'valid' : 'INVALID';
    tr.children[2].className = r.valid ? 'ok' : 'bad';
    tbody.appendChild(tr);
  }
}

function renderPlugins(p) {
  const host = $('plugins');
  host.textContent = '';
  if (!p) return;
  for (const pl of p.plugins) {
    const d = document.createElement('div');
    d.className = 'plugin';
    d.dataset.plugin = pl.name;
    const good = pl.state === 'active' && !pl.last_error;
    const head = document.createElement('div');
    head.innerHTML = '<b></b> <span class="dim"></span> <span></span>';
    head.children[0].textContent = pl.name;
    head.children[1].textContent = pl.kind;
    head.children[2].textContent = `${pl.state} · errors ${pl.error_count} · timeouts ${pl.timeout_count}${pl.last_error ? ' · ' + pl.last_error : ''}`;
    head.children[2].className = good ? 'ok' : 'bad';
    d.appendChild(head);
    if (pl.devices && pl.devices.length) {
      const t = document.createElement('table');
      for (const dev of pl.devices) {
        const tr = document.createElement('tr');
        tr.innerHTML = '<td></td><td></td><td></td>';
        tr.children[0].textContent = dev.name + (dev.node_id ? ` (node ${dev.node_id})` : '');
        tr.children[1].textContent = dev.state;
        tr.children[1].className = dev.state === 'operational' || dev.state === 'ok' ? 'ok' : 'bad';
        tr.children[2].textContent = dev.error_count ? `${dev.error_count} errors ${dev.last_error || ''}` : '';
        t.appendChild(tr);
      }
      d.appendChild(t);
    }
    host.appendChild(d);
  }
}

function renderCalibration(c) {
  const host = $('calibration');
  host.textContent = '';
  const bases = (c && c.bases) || [];
  if (view) view.setCalibratedBases(bases);
  if (!bases.length) {
    host.innerHTML = '<span class="dim">no base calibrated yet</span>';
    return;
  }
  for (const b of bases) {
    const d = document.createElement('div');
    d.className = 'calib';
    d.dataset.base = String(b.base_number);
    const when = b.stamp ? new Date(b.stamp * 1000).toISOString().replace('T', ' ').slice(0, 19) : '';
    d.textContent = `BASE_DATA[${b.base_number}] ${frameText(b.base_in_world)}  residual ${fmt(b.residual_mm, 3)} mm / ${fmt(b.residual_deg, 3)}°  ${when}`;
    if (b.image_url) {
      const img = document.createElement('img');
      img.src = `${b.image_url}?t=${b.stamp || 0}`; // a new calibration replaces the image
      img.alt = `annotated calibration image of base ${b.base_number}`;
      d.appendChild(img);
    }
    host.appendChild(d);
  }
}

function renderDatalists(dl) {
  const ul = $('datalists');
  ul.textContent = '';
  for (const ch of ((dl && dl.changes) || []).slice(-30).reverse()) {
    const li = document.createElement('li');
    li.textContent = `${fmt(ch.robot_time_s, 2)}s ${ch.module}: ${ch.variable} = ${ch.value}`;
    ul.appendChild(li);
  }
}

// ---------------------------------------------------------------- control

/** Why a command is not possible now, or '' if it is. */
function refusal(cmd, r) {
  const h = store.hello;
  if (!store.connected || !h) return 'not connected to the dashboard';
  if (!h.operator) return 'this dashboard has no operator permission';
  if (!h.commands_enabled) return 'this dashboard has no command path (read-only)';
  if (!r || !r.online) return 'cell offline';
  const s = r.topics.state;
  if (!s) return 'no state from the cell yet';
  if (cmd === 'start') {
    if (s.mode !== 'EX') return `remote start only in #EX (mode is ${s.mode})`;
    if (s.ack_pending) return 'an acknowledgement is pending';
    if (!['selected', 'stopped'].includes(s.program_state)) return `program is ${s.program_state}`;
  }
  if (cmd === 'stop' && s.program_state !== 'running') return 'program is not running';
  if (cmd === 'reset' && ['running', 'none'].includes(s.program_state)) return `program is ${s.program_state}`;
  return '';
}

function updateControls() {
  const r = store.selected ? store.robots.get(store.selected) : null;
  const why = [];
  for (const b of document.querySelectorAll('#control-panel button[data-cmd]')) {
    const reason = refusal(b.dataset.cmd, r);
    b.disabled = reason !== '';
    b.title = reason;
    if (reason && !why.includes(reason)) why.push(`${b.dataset.cmd}: ${reason}`);
  }
  $('ov').disabled = refusal('override', r) !== '';
  for (const b of document.querySelectorAll('#messages button.ack, #messages button.softkey')) {
    const reason = refusal(b.dataset.cmd, r);
    b.disabled = reason !== '';
    b.title = reason;
  }
  $('control-why').textContent = why.join('; ');
}

function sendCommand(command, args, what) {
  const r = store.selected ? store.robots.get(store.selected) : null;
  if (!r || !store.ws || store.ws.readyState !== WebSocket.OPEN) return;
  const id = nextId++;
  pending.set(id, what || command);
  store.ws.send(JSON.stringify({ type: 'command', id, cell: r.cell, robot: r.robot, command, args }));
  $('reply').textContent = `${what || command}: sent`;
  $('reply').className = 'dim';
}

$('btn-start').addEventListener('click', () => sendCommand('start', {}));
$('btn-stop').addEventListener('click', () => sendCommand('stop', {}));
$('btn-reset').addEventListener('click', () => sendCommand('reset', {}));
$('ov').addEventListener('input', () => ($('ov-value').textContent = `${$('ov').value} %`));
$('btn-override').addEventListener('click', () =>
  sendCommand('override', { percent: Number($('ov').value) }, `override ${$('ov').value} %`),
);

function drawPlots() {
  const r = store.selected ? store.robots.get(store.selected) : null;
  if (r) {
    r.axes.canvas = $('plot-axes');
    r.speed.canvas = $('plot-speed');
    r.axes.draw();
    r.speed.draw();
  }
}
setInterval(drawPlots, 100);

updateControls();
createView().then(connect);
