// The 2D layout view (SVG, units mm): the roll with the nested patches in their guide
// colours and labels; drag a patch to move it, rotate the selected one; a drop the
// daemon refuses (overlap, off the roll) is shown in red and snaps back.
const NS = 'http://www.w3.org/2000/svg';

function el(name, attrs = {}, parent = null) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

// The nester's frame (x along the roll, y across it, counter-clockwise) shown turned a
// quarter: the roll's width across the screen, its length downwards (SVG y is down, so
// (x, y) → (y, x) is a rotation, not a mirror: patches look as they will be cut).
const T = (p) => [p[1], p[0]];
const pathOf = (pts) => 'M' + pts.map((q) => { const p = T(q); return `${p[0].toFixed(2)},${p[1].toFixed(2)}`; }).join('L') + 'Z';

function bbox(pts) {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const [x, y] of pts) { x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y); }
  return { x0, y0, x1, y1, w: x1 - x0, h: y1 - y0 };
}

export class Layout2D {
  /// onMove(index, dx, dy, rotate) → Promise of the new layout (throws ApiError on refusal);
  /// onCheck(index, dx, dy) → Promise of {ok, overlapping} (nothing moves).
  constructor(svg, { onMove, onCheck, onMessage }) {
    this.svg = svg;
    this.onMove = onMove;
    this.onCheck = onCheck;
    this.onMessage = onMessage;
    this.layout = null;
    this.selected = null;
    this.drag = null;
    svg.addEventListener('pointermove', (e) => this.pointerMove(e));
    svg.addEventListener('pointerup', (e) => this.pointerUp(e));
    svg.addEventListener('pointerdown', (e) => { if (e.target === svg || e.target.classList.contains('sheet')) this.select(null); });
  }

  /// Screen position of a point of the nester's frame (mm).
  screenOf(x, y) {
    const m = this.root.getScreenCTM();
    const [sx, sy] = T([x, y]);
    return { x: m.a * sx + m.c * sy + m.e, y: m.b * sx + m.d * sy + m.f };
  }

  svgPoint(e) {
    const p = this.svg.createSVGPoint();
    p.x = e.clientX;
    p.y = e.clientY;
    return p.matrixTransform(this.root.getScreenCTM().inverse());
  }

  set(layout) {
    this.layout = layout;
    const svg = this.svg;
    svg.innerHTML = '';
    const L = layout.sheet.length_mm, W = layout.sheet.width_mm;
    const unit = Math.max(L, W) / 60;
    const padX = unit * 4, padTop = unit * 3, padBottom = unit * 2;
    svg.setAttribute('viewBox', `${-padX} ${-padTop} ${W + 2 * padX} ${L + padTop + padBottom}`);
    svg.setAttribute('preserveAspectRatio', 'xMidYMin meet');
    this.root = el('g', {}, svg);
    el('rect', { class: 'sheet', x: 0, y: 0, width: W, height: L }, this.root);
    // The roll's width above it, a ruler every 100 mm down its length.
    const head = el('text', { class: 'ruler', x: W / 2, y: -unit * 1.2, 'font-size': unit * 1.2, 'text-anchor': 'middle' }, this.root);
    head.textContent = `roll ${W.toFixed(0)} mm wide · ${L.toFixed(0)} mm used`;
    for (let x = 0; x <= L + 1e-6; x += 100) {
      el('line', { x1: -unit * 0.8, y1: x, x2: 0, y2: x, stroke: '#9aa3ad', 'stroke-width': 1, 'vector-effect': 'non-scaling-stroke' }, this.root);
      const t = el('text', { class: 'ruler', x: -unit * 1.2, y: x, 'font-size': unit * 1.1, 'text-anchor': 'end', 'dominant-baseline': 'central' }, this.root);
      t.textContent = `${x}`;
    }
    this.parts = [];
    for (const part of layout.parts) {
      const g = el('g', { class: 'part' + (part.kind === 'calibration' ? ' calib' : ''), 'data-index': part.index, 'data-testid': `part-${part.index}` }, this.root);
      el('path', { d: pathOf(part.cut), fill: part.colour || '#e9ecef' }, g);
      const b = bbox(part.cut);
      const label = el('text', {}, g);
      const pos = T(part.label_pos || [(b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2]);
      // Readable but inside the patch: at least ~1.6 % of the view, at most 40 % of the patch.
      const size = Math.min(Math.max(part.label_height_mm || 0, unit * 1.6), Math.min(b.w, b.h) * 0.4);
      label.setAttribute('x', pos[0]);
      label.setAttribute('y', pos[1]);
      label.setAttribute('font-size', Math.max(size, unit * 0.8));
      label.textContent = part.label;
      g.addEventListener('pointerdown', (e) => this.pointerDown(e, part, g));
      this.parts[part.index] = g;
    }
    if (this.selected !== null && this.parts[this.selected]) this.parts[this.selected].classList.add('selected');
  }

  select(i) {
    if (this.selected !== null && this.parts?.[this.selected]) this.parts[this.selected].classList.remove('selected');
    this.selected = i;
    if (i !== null && this.parts[i]) this.parts[i].classList.add('selected');
    this.onSelect?.(i);
  }

  pointerDown(e, part, g) {
    e.preventDefault();
    e.stopPropagation();
    this.select(part.index);
    const p = this.svgPoint(e);
    this.drag = { part, g, x0: p.x, y0: p.y, dx: 0, dy: 0 };
    g.classList.add('dragging');
    this.svg.setPointerCapture(e.pointerId);
  }

  pointerMove(e) {
    if (!this.drag) return;
    const p = this.svgPoint(e);
    this.drag.dx = p.x - this.drag.x0;
    this.drag.dy = p.y - this.drag.y0;
    this.drag.g.setAttribute('transform', `translate(${this.drag.dx} ${this.drag.dy})`);
    this.liveCheck();
  }

  // While dragging: asks the daemon (one request at a time) whether the part may go
  // here, and shows the overlap in red.
  async liveCheck() {
    const d = this.drag;
    if (!d || !this.onCheck || d.checking) return;
    d.checking = true;
    const at = [d.dx, d.dy];
    try {
      const r = await this.onCheck(d.part.index, at[1], at[0]);
      if (this.drag !== d) return;
      for (const g of this.parts) g?.classList.remove('overlap');
      if (!r.ok) {
        d.g.classList.add('overlap');
        for (const j of r.overlapping) this.parts[j]?.classList.add('overlap');
      }
    } catch { /* the drop reports it */ }
    d.checking = false;
    if (this.drag === d && (d.dx !== at[0] || d.dy !== at[1])) this.liveCheck();
  }

  async pointerUp() {
    const d = this.drag;
    if (!d) return;
    this.drag = null;
    d.g.classList.remove('dragging');
    for (const g of this.parts) g?.classList.remove('overlap');
    if (Math.hypot(d.dx, d.dy) < 0.5) { d.g.removeAttribute('transform'); return; }
    // Screen (SVG) x is the nester's y and vice versa.
    await this.move(d.part.index, d.dy, d.dx, 0, d.g);
  }

  async rotateSelected(deg = 90) {
    if (this.selected === null) return;
    await this.move(this.selected, 0, 0, deg, this.parts[this.selected]);
  }

  async move(index, dx, dy, rotate, g) {
    try {
      const L = await this.onMove(index, dx, dy, rotate);
      this.set(L);
      this.onMessage?.(rotate ? `Patch ${this.labelOf(index)} rotated` : `Patch ${this.labelOf(index)} moved`, 'good');
    } catch (err) {
      const over = err.body?.error?.overlapping || [];
      g.classList.add('overlap');
      for (const j of over) this.parts[j]?.classList.add('overlap');
      const names = over.map((j) => this.labelOf(j)).join(', ');
      this.onMessage?.(err.status === 409 ? (over.length ? `Refused: would overlap ${names}` : 'Refused: off the roll') : err.message, 'bad');
      setTimeout(() => { if (this.layout) this.set(this.layout); }, 900);
    }
  }

  labelOf(i) {
    const p = this.layout?.parts?.[i];
    return p ? (p.kind === 'calibration' ? 'the 50 mm square' : `#${p.label}`) : `${i}`;
  }
}
