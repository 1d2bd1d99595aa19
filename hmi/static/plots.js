// Per-joint plots drawn on <canvas>: desired vs actual (top) and the tracking error (bottom),
// over the run's time axis, redrawn as the simulated samples are played back.
const DEG = 180 / Math.PI;

function range(values) {
  let lo = Infinity, hi = -Infinity;
  for (const v of values) if (v !== null && Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!Number.isFinite(lo)) return [-1, 1];
  const pad = Math.max((hi - lo) * 0.08, 1e-9 + Math.abs(hi) * 1e-3);
  return [lo - pad, hi + pad];
}

function fmt(v) {
  const a = Math.abs(v);
  return a >= 100 ? v.toFixed(0) : a >= 1 ? v.toFixed(1) : a >= 0.01 ? v.toFixed(3) : v.toExponential(1);
}

export class JointPlots {
  constructor(container, joints) {
    container.innerHTML = "";
    this.joints = joints;
    this.canvases = joints.map((j, i) => {
      const c = document.createElement("canvas");
      c.id = `plot-${i}`;
      c.width = 420; c.height = 170;
      container.appendChild(c);
      return c;
    });
    this.clear(1);
  }

  clear(duration) {
    this.duration = duration;
    this.data = { t: [], q: [], q_des: [], error: [] };
    this.shown = 0;
    this.draw(0);
  }

  append(chunk) {
    for (const key of ["t", "q", "q_des", "error"]) this.data[key].push(...chunk[key]);
  }

  // Draw every sample with index < upto.
  draw(upto) {
    this.shown = upto;
    this.canvases.forEach((c, j) => this.drawJoint(c, j, upto));
  }

  drawJoint(canvas, j, upto) {
    const ctx = canvas.getContext("2d");
    const W = canvas.width, H = canvas.height, left = 46, right = 6;
    const prismatic = this.joints[j].type === "prismatic";
    const scale = prismatic ? 1 : DEG, unit = prismatic ? "m" : "°";
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, W, H);
    const t = this.data.t.slice(0, upto);
    const q = this.data.q.slice(0, upto).map((r) => (r ? r[j] * scale : null));
    const qd = this.data.q_des.slice(0, upto).map((r) => (r ? r[j] * scale : null));
    const e = this.data.error.slice(0, upto).map((r) => (r && r[j] !== null ? r[j] * scale : null));
    const panels = [
      { top: 16, h: (H - 40) * 0.6, series: [[qd, "#7a8794", [5, 3]], [q, "#1f5fc4", []]],
        label: `q${j + 1} desired vs actual (${unit})` },
      { top: 24 + (H - 40) * 0.6, h: (H - 40) * 0.4, series: [[e, "#c62828", []]],
        label: `error (${unit})` },
    ];
    const x = (s) => left + (W - left - right) * (s / this.duration);
    ctx.font = "10px system-ui, sans-serif";
    for (const p of panels) {
      const [lo, hi] = range(p.series.flatMap((s) => s[0]));
      const y = (v) => p.top + p.h * (1 - (v - lo) / (hi - lo));
      ctx.strokeStyle = "#d7dde3"; ctx.lineWidth = 1; ctx.setLineDash([]);
      ctx.strokeRect(left, p.top, W - left - right, p.h);
      if (lo < 0 && hi > 0) { ctx.beginPath(); ctx.moveTo(left, y(0)); ctx.lineTo(W - right, y(0)); ctx.stroke(); }
      ctx.fillStyle = "#4a5561";
      ctx.fillText(p.label, left + 4, p.top - 3);
      ctx.fillText(fmt(hi), 2, p.top + 9);
      ctx.fillText(fmt(lo), 2, p.top + p.h);
      for (const [values, colour, dash] of p.series) {
        ctx.strokeStyle = colour; ctx.lineWidth = 1.6; ctx.setLineDash(dash);
        ctx.beginPath();
        let pen = false;
        values.forEach((v, i) => {
          if (v === null) { pen = false; return; }
          if (pen) ctx.lineTo(x(t[i]), y(v)); else ctx.moveTo(x(t[i]), y(v));
          pen = true;
        });
        ctx.stroke();
      }
    }
    ctx.setLineDash([]);
    ctx.fillStyle = "#4a5561";
    ctx.fillText("0", left, H - 4);
    ctx.fillText(`${this.duration} s`, W - right - 28, H - 4);
    if (upto > 0) ctx.fillText(`t = ${t[upto - 1].toFixed(2)} s`, W / 2 - 20, H - 4);
  }

  // Pixels that are not the white background, for the page's self-check and the tests.
  inked(j) {
    const c = this.canvases[j];
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200) n++;
    return n;
  }
}
