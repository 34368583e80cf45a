// A strip chart on a 2D canvas: several series over the last `windowS` seconds of robot time.

const COLORS = ['#e6194b', '#3cb44b', '#4363d8', '#f58231', '#911eb4', '#008080', '#9a6324'];

export class StripChart {
  constructor(canvas, { labels, windowS = 10, unit = '' }) {
    this.canvas = canvas;
    this.labels = labels;
    this.windowS = windowS;
    this.unit = unit;
    this.samples = []; // [t, values[]]
    this.dirty = true;
  }

  clear() {
    this.samples = [];
    this.dirty = true;
  }

  push(t, values) {
    const last = this.samples[this.samples.length - 1];
    if (last && t < last[0]) this.samples = []; // the cell restarted its clock
    if (last && t === last[0]) return;
    this.samples.push([t, values.slice()]);
    const from = t - this.windowS;
    let drop = 0;
    while (drop < this.samples.length && this.samples[drop][0] < from) drop++;
    if (drop > 0) this.samples.splice(0, drop);
    this.dirty = true;
  }

  draw() {
    if (!this.dirty) return;
    this.dirty = false;
    const c = this.canvas;
    const w = c.clientWidth || c.width, h = c.clientHeight || c.height;
    if (c.width !== w || c.height !== h) {
      c.width = w;
      c.height = h;
    }
    const g = c.getContext('2d');
    g.clearRect(0, 0, w, h);
    g.font = '11px sans-serif';
    if (this.samples.length < 2) {
      g.fillStyle = '#888';
      g.fillText('waiting for data', 8, 16);
      return;
    }
    let lo = Infinity, hi = -Infinity;
    for (const [, v] of this.samples) {
      for (const x of v) {
        if (x < lo) lo = x;
        if (x > hi) hi = x;
      }
    }
    if (hi - lo < 1e-6) {
      hi += 1;
      lo -= 1;
    }
    const pad = (hi - lo) * 0.05;
    lo -= pad;
    hi += pad;
    const t1 = this.samples[this.samples.length - 1][0];
    const t0 = t1 - this.windowS;
    const left = 44, right = w - 4, top = 4, bottom = h - 16;
    const X = (t) => left + ((t - t0) / this.windowS) * (right - left);
    const Y = (v) => bottom - ((v - lo) / (hi - lo)) * (bottom - top);
    g.strokeStyle = '#ccc';
    g.strokeRect(left, top, right - left, bottom - top);
    g.fillStyle = '#555';
    const label = (v) => (Math.abs(hi - lo) >= 10 ? v.toFixed(0) : Math.abs(hi - lo) >= 1 ? v.toFixed(1) : v.toFixed(3));
    g.fillText(label(hi), 2, top + 10);
    g.fillText(label(lo), 2, bottom);
    g.fillText(`-${this.windowS}s`, left, h - 3);
    g.fillText(this.unit, right - 40, h - 3);
    const n = this.labels.length;
    for (let s = 0; s < n; s++) {
      g.strokeStyle = COLORS[s % COLORS.length];
      g.beginPath();
      this.samples.forEach(([t, v], i) => {
        if (i === 0) g.moveTo(X(t), Y(v[s]));
        else g.lineTo(X(t), Y(v[s]));
      });
      g.stroke();
      g.fillStyle = COLORS[s % COLORS.length];
      g.fillText(this.labels[s], left + 6 + s * 34, top + 12);
    }
  }
}
