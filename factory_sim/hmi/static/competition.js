// A Robot@Factory Lite round replayed from the server's frames: the field, the AGVs and parts.
import {View2D} from "./floor.js";

const AGV_COLOURS = ["#ff7f0e", "#9467bd", "#8c564b", "#e377c2"];
const PART_COLOURS = {R: "#d62728", G: "#2ca02c", B: "#1f77b4", "?": "#cccccc"};
// Frame times are multiples of the step to a millisecond; this much of a step is rounding.
const FRAME_TOLERANCE = 1e-6;
// Room round the sheet (pixels) for the warehouses' names outside it and the scale bar.
const FIELD_MARGIN = 40;

export class RoundPlayer {
  constructor(canvas) {
    this.canvas = canvas;
    this.round = null;
    this.t = 0;
    this.shown = -1;   // the index of the frame drawn last (read by the page's tests)
  }
  load(round) {
    this.round = round;
    this.t = 0;
    const [min, max] = round.field.bounds;
    this.view = new View2D(this.canvas, min, max, FIELD_MARGIN, 0);
  }
  get end() {
    return this.round ? this.round.frames[this.round.frames.length - 1][0] : 0;
  }
  advance(dt) {
    if (this.round) this.t = Math.min(this.end, this.t + dt);
  }
  // The index of the frame at or just before time t. Frame k is at k × step, and t / step
  // is not exact in floating point (148.6 / 0.2 = 742.999…), so a t within a microsecond of a
  // frame's time counts as that frame; past the end it is the last frame.
  frameIndex(t) {
    const {frames, frame_s: step} = this.round;
    return Math.max(0, Math.min(frames.length - 1, Math.floor(t / step + FRAME_TOLERANCE)));
  }
  // AGV positions at time t, interpolated between the two frames around it.
  agvsAt(t) {
    const {frames, frame_s: step} = this.round;
    const k = this.frameIndex(t);
    const a = frames[k], b = frames[Math.min(frames.length - 1, k + 1)];
    const f = Math.min(1, Math.max(0, (t - a[0]) / step));
    return a[1].map((p, i) => {
      const q = b[1][i];
      if (!p || !q) return p;
      return [p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])];
    });
  }
  draw() {
    const ctx = this.canvas.getContext("2d");
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    if (!this.round) return;
    const {view} = this, field = this.round.field;
    const [min, max] = field.bounds;
    const [u0, v0] = view.px(min[0], max[1]), [u1, v1] = view.px(max[0], min[1]);
    ctx.fillStyle = "#fff";
    ctx.fillRect(u0, v0, u1 - u0, v1 - v0);
    ctx.strokeStyle = "#999";
    ctx.strokeRect(u0, v0, u1 - u0, v1 - v0);
    ctx.strokeStyle = "#111";
    ctx.lineWidth = Math.max(1, field.line_width * view.scale);
    for (const line of field.lines) { view.polyline(ctx, line); ctx.stroke(); }
    ctx.lineWidth = 1;
    ctx.fillStyle = "#777";
    for (const [x0, y0, x1, y1] of field.walls) {
      const [a, b] = view.px(x0, y1), [c, d] = view.px(x1, y0);
      ctx.fillRect(a, b, c - a, d - b);
    }
    ctx.setLineDash([4, 3]);
    ctx.strokeStyle = "#444";
    for (const [x0, y0, x1, y1] of field.starts) {
      const [a, b] = view.px(x0, y1), [c, d] = view.px(x1, y0);
      ctx.strokeRect(a, b, c - a, d - b);
    }
    ctx.setLineDash([]);
    ctx.fillStyle = "#333";
    ctx.font = "12px system-ui";
    for (const [x0, y0, , y1, name] of field.starts) {   // on the area's outer side
      const up = y0 + y1 > min[1] + max[1];
      const [a, b] = view.px(x0, up ? y1 : y0);
      ctx.fillText(`start ${name}`, a, up ? b - 4 : b + 14);
    }
    ctx.font = "bold 13px system-ui";
    ctx.textAlign = "center";
    for (const label of field.labels) {
      const [u, v] = view.px(label.at[0], label.at[1]);
      ctx.textBaseline = label.above ? "bottom" : "top";
      ctx.fillText(label.text, u, label.above ? v - 4 : v + 4);
    }
    ctx.textAlign = "start";
    ctx.textBaseline = "alphabetic";
    view.scaleBar(ctx);
    for (const p of field.places) {
      const [u, v] = view.px(p.at[0], p.at[1]);
      ctx.strokeStyle = "#444";
      ctx.strokeRect(u - 5, v - 5, 10, 10);
    }
    this.shown = this.frameIndex(this.t);
    const frame = this.round.frames[this.shown];
    for (const [x, y, letter] of frame[2]) {
      const [u, v] = view.px(x, y);
      ctx.fillStyle = PART_COLOURS[letter] || PART_COLOURS["?"];
      ctx.fillRect(u - 6, v - 6, 12, 12);
      ctx.strokeStyle = "#000";
      ctx.strokeRect(u - 6, v - 6, 12, 12);
    }
    this.agvsAt(this.t).forEach((p, i) => {
      if (!p) return;
      const [u, v] = view.px(p[0], p[1]);
      ctx.beginPath();
      ctx.arc(u, v, 10, 0, 2 * Math.PI);
      ctx.fillStyle = AGV_COLOURS[i % AGV_COLOURS.length];
      ctx.fill();
      ctx.strokeStyle = "#000";
      ctx.stroke();
      ctx.fillStyle = "#000";
      ctx.font = "11px system-ui";
      ctx.fillText(`AGV ${this.round.agvs[i]}`, u + 12, v - 10);
    });
  }
}
