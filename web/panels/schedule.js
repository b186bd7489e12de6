// Schedule editor: rows of (episodes, direction) for training and (steps, direction) for replay,
// the seed's presets, and the text form the core parses ("2500:+x,2500:+z").
export const PRESETS = {
  'exp1': [[10000, '+x']],
  'exp2-1': [[1250, '+x'], [1250, '+z'], [1250, '-x'], [1250, '-z'], [1250, '-x'], [1250, '+z'], [1250, '+x'], [1250, '-z']],
  'exp2-2': [[2500, '+x'], [2500, '+z'], [2500, '-x'], [2500, '-z']],
};

const DIRECTIONS = ['+x', '+z', '-x', '-z', '45deg', '135deg', '225deg', '315deg'];

export class RowsEditor {
  constructor(tbody, addButton, { amountLabel = 'episodes', defaultAmount = 1000 } = {}) {
    this.tbody = tbody;
    this.amountLabel = amountLabel;
    this.defaultAmount = defaultAmount;
    this.onChange = null;
    addButton.onclick = () => { this.addRow(defaultAmount, '+x'); this.onChange?.(); };
    if (!document.getElementById('directions')) {
      const dl = document.createElement('datalist');
      dl.id = 'directions';
      for (const d of DIRECTIONS) dl.append(new Option(d, d));
      document.body.append(dl);
    }
  }

  addRow(amount, direction) {
    const tr = document.createElement('tr');
    tr.innerHTML = `<td><input type="number" min="1" step="1" aria-label="${this.amountLabel}"></td>
      <td><input list="directions" aria-label="direction" title="+x, -z, 30deg, 0.5rad ..."></td>
      <td><button type="button" class="small" title="remove row">×</button></td>`;
    const [amountIn, dirIn] = tr.querySelectorAll('input');
    amountIn.value = String(amount);
    dirIn.value = direction;
    tr.querySelector('button').onclick = () => { tr.remove(); this.onChange?.(); };
    amountIn.oninput = dirIn.oninput = () => this.onChange?.();
    this.tbody.append(tr);
  }

  setRows(rows) {
    this.tbody.replaceChildren();
    for (const [a, d] of rows) this.addRow(a, d);
    this.onChange?.();
  }

  rows() {
    return [...this.tbody.querySelectorAll('tr')].map((tr) => {
      const [a, d] = tr.querySelectorAll('input');
      return [Number(a.value), d.value.trim()];
    });
  }

  total() { return this.rows().reduce((s, [a]) => s + (Number.isFinite(a) ? a : 0), 0); }

  // The schedule text for the core; it validates (bad rows come back as a readable error).
  text() {
    const rows = this.rows();
    if (!rows.length) throw new Error(`the schedule is empty: add a row of ${this.amountLabel} and a direction`);
    return rows.map(([a, d]) => `${a}:${d || '?'}`).join(',');
  }
}

// Direction from arrow keys / WASD relative to the camera, or from dragging the compass.
export class Compass {
  constructor(canvas, onAngle) {
    this.canvas = canvas;
    this.g = canvas.getContext('2d');
    this.angle = 0;
    this.onAngle = onAngle;
    let dragging = false;
    const set = (e) => {
      const r = canvas.getBoundingClientRect();
      const x = e.clientX - r.left - r.width / 2, y = e.clientY - r.top - r.height / 2;
      // Top-down map: x to the right, z up on the page, so z = -y.
      if (x * x + y * y > 4) this.set(Math.atan2(-y, x));
    };
    canvas.addEventListener('pointerdown', (e) => { dragging = true; canvas.setPointerCapture(e.pointerId); set(e); });
    canvas.addEventListener('pointermove', (e) => dragging && set(e));
    canvas.addEventListener('pointerup', () => { dragging = false; });
    // Keyboard: left turns counter-clockwise (toward +z from +x), right clockwise, 15 degrees a press.
    canvas.addEventListener('keydown', (e) => {
      const turn = { ArrowLeft: 1, ArrowUp: 1, ArrowRight: -1, ArrowDown: -1 }[e.key];
      if (!turn) return;
      this.set(this.angle + (turn * Math.PI) / 12);
      e.preventDefault();
      e.stopPropagation();
    });
    this.draw();
  }

  set(angle) {
    this.angle = ((angle % (2 * Math.PI)) + 2 * Math.PI) % (2 * Math.PI);
    this.canvas.setAttribute('aria-valuenow', String(Math.round((this.angle * 180) / Math.PI) % 360));
    this.draw();
    this.onAngle?.(this.angle);
  }

  draw() {
    const { g, canvas } = this, c = canvas.width / 2, r = c - 8;
    g.clearRect(0, 0, canvas.width, canvas.height);
    g.fillStyle = '#67727e'; g.font = '10px sans-serif'; g.textAlign = 'center'; g.textBaseline = 'middle';
    g.fillText('+x', c + r, c); g.fillText('-x', c - r, c); g.fillText('+z', c, c - r); g.fillText('-z', c, c + r);
    const x = Math.cos(this.angle), y = -Math.sin(this.angle);
    g.strokeStyle = '#2563eb'; g.lineWidth = 3;
    g.beginPath(); g.moveTo(c, c); g.lineTo(c + x * (r - 10), c + y * (r - 10)); g.stroke();
    g.fillStyle = '#2563eb'; g.beginPath(); g.arc(c + x * (r - 10), c + y * (r - 10), 4, 0, 2 * Math.PI); g.fill();
  }
}
