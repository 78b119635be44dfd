// The four gas sensors over the last minute, raw (thin) and filtered (thick), with the
// threshold: the live counterpart of the thesis' Fig. 6.27.
import {SENSOR_COLOURS} from "./floor.js";

const WINDOW_S = 60;

export class GasChart {
  constructor(canvas) {
    this.canvas = canvas;
    this.names = [];
    this.samples = [];   // [t, raw[], filtered[]]
    this.threshold = 0;
  }
  reset(names, threshold) {
    this.names = names;
    this.threshold = threshold;
    this.samples = [];
  }
  push(t, raw, filtered) {
    const last = this.samples[this.samples.length - 1];
    if (last && t < last[0]) this.samples = [];
    this.samples.push([t, raw, filtered]);
    while (this.samples.length && this.samples[0][0] < t - WINDOW_S) this.samples.shift();
  }
  draw() {
    const {canvas} = this;
    const ctx = canvas.getContext("2d");
    const w = canvas.width, h = canvas.height, left = 28, bottom = 16, top = 14;
    ctx.clearRect(0, 0, w, h);
    const end = this.samples.length ? this.samples[this.samples.length - 1][0] : 0;
    const start = Math.max(0, end - WINDOW_S);
    let peak = this.threshold * 1.2;
    for (const [, raw] of this.samples) for (const v of raw) if (v !== null) peak = Math.max(peak, v);
    const high = Math.min(100, Math.max(10, Math.ceil(peak / 10) * 10));
    const x = (t) => left + ((t - start) / WINDOW_S) * (w - left - 4);
    const y = (v) => h - bottom - (v / high) * (h - bottom - top);
    ctx.strokeStyle = "#ccc";
    ctx.fillStyle = "#555";
    ctx.font = "10px system-ui";
    for (let v = 0; v <= high; v += high / 5) {
      ctx.beginPath(); ctx.moveTo(left, y(v)); ctx.lineTo(w - 4, y(v)); ctx.stroke();
      ctx.fillText(String(Math.round(v)), 2, y(v) + 3);
    }
    ctx.fillText(`t = ${start.toFixed(0)}–${(start + WINDOW_S).toFixed(0)} s`, left, h - 3);
    ctx.setLineDash([4, 3]);
    ctx.strokeStyle = "#c62828";
    ctx.beginPath(); ctx.moveTo(left, y(this.threshold)); ctx.lineTo(w - 4, y(this.threshold));
    ctx.stroke();
    ctx.setLineDash([]);
    this.names.forEach((name, k) => {
      for (const [which, width, alpha] of [[1, 1, 0.45], [2, 2, 1]]) {
        ctx.strokeStyle = SENSOR_COLOURS[k % SENSOR_COLOURS.length];
        ctx.globalAlpha = alpha;
        ctx.lineWidth = width;
        ctx.beginPath();
        this.samples.forEach((s, i) => {
          const v = s[which][k] ?? 0;
          if (i === 0) ctx.moveTo(x(s[0]), y(v)); else ctx.lineTo(x(s[0]), y(v));
        });
        ctx.stroke();
      }
      ctx.globalAlpha = 1;
      ctx.lineWidth = 1;
      ctx.fillStyle = SENSOR_COLOURS[k % SENSOR_COLOURS.length];
      ctx.fillText(name, left + 6 + k * 60, 10);
    });
  }
}
