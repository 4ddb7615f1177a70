// The panel: the controller's status, the run's closest approach, and two live plots (the
// minimum distance against d_safe / d_lim, and the arm angle). Raw SI values sit in each cell's
// data-value attribute, for tests and tools; the text is for people.
const MODES = ['normal', 'avoiding', 'emergency', 'degenerate', 'fallback requested', 'safe hold'];
const PLOT_SECONDS = 30;

function cell(id, text, value) {
  const el = document.getElementById(id);
  el.textContent = text;
  el.dataset.value = value === null || value === undefined ? '' : String(value);
  return el;
}

const mm = (v) => (v === null || v === undefined ? '–' : `${(v * 1e3).toFixed(1)} mm`);
const deg = (v) => `${(v * 180 / Math.PI).toFixed(2)}°`;
// A status's diagnostic by name; null when absent or not computed.
const diagnostic = (s, name) => {
  const d = (s.diagnostics || []).find(([n]) => n === name);
  return d ? d[1] : null;
};

// A small time plot of one series; horizontal reference lines in their own colours.
class Plot {
  constructor(id, scale, lines = []) {
    this.canvas = document.getElementById(id);
    this.scale = scale;
    this.lines = lines;
    this.t = [];
    this.v = [];
  }
  reset(t, v) { this.t = t.slice(); this.v = v.slice(); }
  push(t, v) {
    if (this.t.length && t < this.t[this.t.length - 1]) { this.t = []; this.v = []; }
    this.t.push(t);
    this.v.push(v);
    if (this.t.length > 20000) { this.t.splice(0, 10000); this.v.splice(0, 10000); }
  }
  draw() {
    const c = this.canvas, g = c.getContext('2d');
    g.clearRect(0, 0, c.width, c.height);
    if (!this.t.length) return;
    const t1 = this.t[this.t.length - 1], t0 = Math.max(this.t[0], t1 - PLOT_SECONDS);
    let lo = Infinity, hi = -Infinity;
    for (let i = 0; i < this.t.length; i++) {
      if (this.t[i] < t0 || this.v[i] === null) continue;
      lo = Math.min(lo, this.v[i] * this.scale);
      hi = Math.max(hi, this.v[i] * this.scale);
    }
    for (const l of this.lines) { lo = Math.min(lo, l.v * this.scale); hi = Math.max(hi, l.v * this.scale); }
    if (!isFinite(lo)) return;
    if (hi - lo < 1e-6) { hi += 1; lo -= 1; }
    const pad = 0.08 * (hi - lo);
    lo -= pad; hi += pad;
    const x = (t) => ((t - t0) / Math.max(t1 - t0, 1e-3)) * (c.width - 4) + 2;
    const y = (v) => c.height - 2 - ((v * this.scale - lo) / (hi - lo)) * (c.height - 4);
    for (const l of this.lines) {
      g.strokeStyle = l.color;
      g.beginPath(); g.moveTo(0, y(l.v)); g.lineTo(c.width, y(l.v)); g.stroke();
    }
    g.strokeStyle = '#4fc3f7';
    g.beginPath();
    let pen = false;
    for (let i = 0; i < this.t.length; i++) {
      if (this.t[i] < t0 || this.v[i] === null) { pen = false; continue; }
      if (pen) g.lineTo(x(this.t[i]), y(this.v[i])); else g.moveTo(x(this.t[i]), y(this.v[i]));
      pen = true;
    }
    g.stroke();
    g.fillStyle = '#8b97a5';
    g.fillText(`${hi.toFixed(1)}`, 2, 10);
    g.fillText(`${lo.toFixed(1)}`, 2, c.height - 3);
  }
}

export class Panel {
  constructor() {
    this.distance = new Plot('plot-d', 1e3);
    this.psi = new Plot('plot-psi', 180 / Math.PI);
  }
  setThresholds(dSafe, dLim) {
    this.distance.lines = [{ v: dSafe, color: '#ffb000' }, { v: dLim, color: '#ff4d4d' }];
  }
  setHistory(h) {
    this.distance.reset(h.t, h.d_min);
    this.psi.reset(h.t, h.psi);
  }
  update(frame) {
    cell('t', `${frame.t.toFixed(2)} s`, frame.t);
    const s = frame.status;
    if (s) {
      cell('mode', MODES[s.mode] || String(s.mode), s.mode).className = `v mode-${s.mode}`;
      cell('law', s.law, s.law);
      this.showDiagnostics(s.diagnostics || []);
      cell('ee-error', mm(s.ee_error), s.ee_error);
    }
    const dNow = s ? s.d_min : frame.d_report;
    cell('d-min', mm(dNow), dNow);
    const c = frame.closest;
    cell('closest', c && c.d !== null ? `${mm(c.d)} at ${c.t.toFixed(2)} s` : '–', c ? c.d : null);
    const d = frame.d_report !== undefined ? frame.d_report : (s ? s.d_min : null);
    this.distance.push(frame.t, d);
    if (s) this.psi.push(frame.t, diagnostic(s, 'psi'));
  }
  // The law's own values by name (ControllerStatus.diagnostics), a row each; an arm angle in
  // degrees, the rest as sent (SI).
  showDiagnostics(list) {
    const table = document.getElementById('diagnostics');
    for (const [name, value] of list) {
      const id = `diagnostic-${name}`;
      if (!document.getElementById(id)) {
        const row = table.insertRow();
        row.insertCell().textContent = name;
        const v = row.insertCell();
        v.className = 'v';
        v.id = id;
      }
      const text = value === null ? '–' : name === 'psi' ? deg(value) : Number(value).toPrecision(4);
      cell(id, text, value);
    }
  }
  draw() { this.distance.draw(); this.psi.draw(); }
}
