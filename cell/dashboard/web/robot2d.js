// Fallback robot view on a 2D canvas for browsers without WebGL: a side view (X-Z) and a top
// view (X-Y) of the same OPW chain, TCP trace and frames as the 3D view.
import { frameMatrix, multiply, opwChain, translation } from './kin.js';

const TRACE_POINTS = 1500;

export class RobotView2D {
  constructor(container) {
    this.kind = '2d';
    this.canvas = document.createElement('canvas');
    this.canvas.style.width = '100%';
    this.canvas.style.height = '100%';
    container.appendChild(this.canvas);
    this.container = container;
    this.opw = null;
    this.trace = [];
    this.pose = null;
    this.bases = [];
    this.dirty = true;
    const loop = () => {
      if (this.dirty) {
        this.dirty = false;
        this.draw();
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  setModel(opw) {
    this.opw = opw;
    this.reach = Math.abs(opw.a1) + Math.abs(opw.c2) + Math.abs(opw.c3) + Math.abs(opw.c4) + Math.abs(opw.a2);
    this.dirty = true;
  }

  setPose(axes, tool, base, tcp) {
    if (!this.opw) return;
    const { points, flange } = opwChain(this.opw, axes);
    const tcpM = multiply(flange, frameMatrix(tool));
    this.pose = { points, tcpM, baseM: frameMatrix(base) };
    const p = tcp || translation(tcpM);
    const last = this.trace[this.trace.length - 1];
    if (!last || Math.hypot(last[0] - p[0], last[1] - p[1], last[2] - p[2]) > 0.5) {
      this.trace.push(p);
      if (this.trace.length > TRACE_POINTS) this.trace.shift();
    }
    this.dirty = true;
  }

  clearTrace() {
    this.trace = [];
    this.dirty = true;
  }

  setCalibratedBases(bases) {
    this.bases = bases.map((b) => frameMatrix(b.base_in_world));
    this.dirty = true;
  }

  draw() {
    const c = this.canvas;
    const w = this.container.clientWidth || 400, h = this.container.clientHeight || 300;
    if (c.width !== w || c.height !== h) {
      c.width = w;
      c.height = h;
    }
    const g = c.getContext('2d');
    g.fillStyle = '#f4f6f8';
    g.fillRect(0, 0, w, h);
    g.fillStyle = '#666';
    g.font = '11px sans-serif';
    g.fillText('side view (X-Z)', 6, 14);
    g.fillText('top view (X-Y)', w / 2 + 6, 14);
    if (!this.pose) return;
    const scale = (Math.min(w / 2, h) * 0.8) / (this.reach || 2000);
    const views = [
      { ox: w * 0.25, oy: h * 0.85, u: 0, v: 2 }, // side: X right, Z up
      { ox: w * 0.75, oy: h * 0.5, u: 0, v: 1 }, // top: X right, Y up
    ];
    for (const view of views) {
      const P = (p) => [view.ox + p[view.u] * scale, view.oy - p[view.v] * scale];
      g.strokeStyle = '#1f6feb';
      g.beginPath();
      this.trace.forEach((p, i) => (i ? g.lineTo(...P(p)) : g.moveTo(...P(p))));
      g.stroke();
      g.strokeStyle = '#f28c28';
      g.lineWidth = 6;
      g.beginPath();
      this.pose.points.forEach((p, i) => (i ? g.lineTo(...P(p)) : g.moveTo(...P(p))));
      g.stroke();
      g.lineWidth = 1;
      const frame = (m, len) => {
        const o = translation(m);
        const cols = [
          ['#d00', [m[0], m[4], m[8]]],
          ['#0a0', [m[1], m[5], m[9]]],
          ['#00d', [m[2], m[6], m[10]]],
        ];
        for (const [color, d] of cols) {
          g.strokeStyle = color;
          g.beginPath();
          g.moveTo(...P(o));
          g.lineTo(...P([o[0] + d[0] * len, o[1] + d[1] * len, o[2] + d[2] * len]));
          g.stroke();
        }
      };
      frame([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], 300);
      frame(this.pose.baseM, 200);
      frame(this.pose.tcpM, 120);
      for (const b of this.bases) frame(b, 150);
    }
  }
}
