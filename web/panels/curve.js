// Learning curve (uPlot): the return of every episode and its running mean, live while training.
import uPlot from 'uplot';

export class Curve {
  constructor(el) {
    this.el = el;
    this.reset();
  }

  reset() {
    this.x = []; this.y = []; this.mean = [];
    this.window = [];
    this.sum = 0;
    this.plot?.destroy();
    const width = this.el.clientWidth || 350;
    this.plot = new uPlot({
      width, height: 200,
      scales: { x: { time: false } },
      axes: [{ label: 'episode', size: 36 }, { label: 'return', size: 46 }],
      legend: { show: false },
      cursor: { drag: { x: false, y: false } },
      series: [{}, { stroke: 'rgba(37,99,235,0.35)', width: 1, points: { show: false } },
               { stroke: '#e8590c', width: 2, points: { show: false } }],
    }, [this.x, this.y, this.mean], this.el);
    this.dirty = false;
  }

  get points() { return this.x.length; }

  add(returns) {
    for (const r of returns) {
      this.window.push(r);
      this.sum += r;
      if (this.window.length > 100) this.sum -= this.window.shift();
      this.x.push(this.x.length + 1);
      this.y.push(r);
      this.mean.push(this.sum / this.window.length);
    }
    this.dirty = true;
  }

  // Called once per animation frame: redraws at most then. Long runs are drawn as at most
  // ~1500 buckets (mean of the returns in each), so a redraw stays cheap.
  draw() {
    if (!this.dirty) return;
    this.dirty = false;
    const n = this.x.length, per = Math.max(1, Math.ceil(n / 1500));
    if (per === 1) return this.plot.setData([this.x, this.y, this.mean]);
    const x = [], y = [], m = [];
    for (let i = 0; i < n; i += per) {
      const j = Math.min(n, i + per);
      let s = 0;
      for (let k = i; k < j; k++) s += this.y[k];
      x.push(this.x[j - 1]); y.push(s / (j - i)); m.push(this.mean[j - 1]);
    }
    this.plot.setData([x, y, m]);
  }
}
