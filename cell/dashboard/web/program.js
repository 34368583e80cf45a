// KRL program view as the teach pendant shows it: FOLDs closed with their names and expandable,
// the main-run pointer and the advance-run pointer marked on their lines (or on the header of the
// closed FOLD that contains them).

/**
 * Parses KRL source text into a tree of lines and folds.
 * A fold starts at a line whose first non-blank text is ";FOLD" (its name is the text up to the
 * next ";%" or the end of the line) and ends at the matching ";ENDFOLD".
 * @returns {Array<{kind:'line', line:number, text:string} |
 *                 {kind:'fold', line:number, end:number, name:string, children:Array}>}
 */
export function parseFolds(text) {
  const lines = text.split(/\r?\n/);
  if (lines.length > 0 && lines[lines.length - 1] === '') lines.pop(); // final newline
  const root = [];
  const stack = [{ children: root }];
  lines.forEach((raw, i) => {
    const n = i + 1;
    const trimmed = raw.trimStart();
    const upper = trimmed.toUpperCase();
    if (upper.startsWith(';FOLD')) {
      let name = trimmed.slice(5);
      const cut = name.indexOf(';%');
      if (cut >= 0) name = name.slice(0, cut);
      const fold = { kind: 'fold', line: n, end: n, name: name.trim() || 'FOLD', children: [] };
      stack[stack.length - 1].children.push(fold);
      stack.push(fold);
      return;
    }
    if (upper.startsWith(';ENDFOLD') && stack.length > 1) {
      const fold = stack.pop();
      fold.end = n;
      return;
    }
    stack[stack.length - 1].children.push({ kind: 'line', line: n, text: raw });
  });
  // Unterminated folds end at the last line.
  for (let k = stack.length - 1; k > 0; k--) stack[k].end = lines.length;
  return root;
}

export class ProgramView {
  constructor(root) {
    this.root = root;
    this.module = null;
    this.text = null;
    this.open = new Set(); // fold start lines the user opened
    this.main = null;
    this.advance = null;
  }

  /** Shows `text` of module `name` (re-renders only when it changed); `why`: the reason when
   *  there is no text (null: the cell publishes none). */
  setSource(name, text, why = null) {
    if (name === this.module && text === this.text && why === this.why) return;
    this.module = name;
    this.text = text;
    this.why = why;
    this.open.clear();
    this.tree = text == null ? null : parseFolds(text);
    this.render();
  }

  /** Pointers: {module, line} each, or null. */
  setPointers(main, advance) {
    const same = (p, q) => (p && q ? p.module === q.module && p.line === q.line : p === q);
    if (same(main, this.main) && same(advance, this.advance)) return;
    this.main = main;
    this.advance = advance;
    this.mark();
  }

  render() {
    const root = this.root;
    root.textContent = '';
    if (!this.tree) {
      const p = document.createElement('div');
      p.className = 'placeholder';
      p.textContent = !this.module
        ? 'No program selected.'
        : this.why
          ? `Source of ${this.module} not shown: ${this.why}.`
          : `Source of ${this.module} not available: the cell publishes no program text ` +
            `(krcell/<cell>/<robot>/program); for such a cell start the dashboard with --programs DIR.`;
      root.appendChild(p);
      return;
    }
    const build = (nodes, parent) => {
      for (const node of nodes) {
        if (node.kind === 'line') {
          const div = document.createElement('div');
          div.className = 'prog-line';
          div.dataset.line = String(node.line);
          const num = document.createElement('span');
          num.className = 'ln';
          num.textContent = String(node.line);
          const code = document.createElement('span');
          code.className = 'code';
          code.textContent = node.text;
          div.append(num, code);
          parent.appendChild(div);
        } else {
          const wrap = document.createElement('div');
          wrap.className = 'fold' + (this.open.has(node.line) ? ' open' : '');
          wrap.dataset.line = String(node.line);
          wrap.dataset.end = String(node.end);
          const head = document.createElement('div');
          head.className = 'prog-line fold-head';
          head.dataset.foldLine = String(node.line);
          const num = document.createElement('span');
          num.className = 'ln';
          num.textContent = String(node.line);
          const code = document.createElement('span');
          code.className = 'code';
          code.textContent = node.name;
          head.append(num, code);
          head.addEventListener('click', () => {
            if (this.open.has(node.line)) this.open.delete(node.line);
            else this.open.add(node.line);
            wrap.classList.toggle('open');
            this.mark();
          });
          const body = document.createElement('div');
          body.className = 'fold-body';
          build(node.children, body);
          wrap.append(head, body);
          parent.appendChild(wrap);
        }
      }
    };
    build(this.tree, root);
    this.mark();
  }

  /** The element that shows `line`: the line itself, or the outermost closed fold around it. */
  elementFor(line) {
    let el = this.root.querySelector(`.prog-line[data-line="${line}"]`);
    if (!el) {
      // A fold header or ENDFOLD line itself: mark the header.
      for (const f of this.root.querySelectorAll('.fold')) {
        if (Number(f.dataset.line) === line || Number(f.dataset.end) === line) {
          el = f.querySelector(':scope > .fold-head');
          break;
        }
      }
    }
    if (!el) return null;
    let shown = el;
    for (let p = el.parentElement; p && p !== this.root; p = p.parentElement) {
      if (p.classList.contains('fold') && !p.classList.contains('open')) {
        shown = p.querySelector(':scope > .fold-head');
      }
    }
    return shown;
  }

  mark() {
    for (const el of this.root.querySelectorAll('.main-run, .advance-run')) {
      el.classList.remove('main-run', 'advance-run');
      delete el.dataset.pointerLine;
    }
    const place = (p, cls) => {
      if (!p || p.module == null || this.module == null) return;
      if (p.module.toUpperCase() !== this.module.toUpperCase()) return;
      const el = this.elementFor(p.line);
      if (!el) return;
      el.classList.add(cls);
      if (cls === 'main-run') {
        el.dataset.pointerLine = String(p.line);
        if (typeof el.scrollIntoView === 'function') el.scrollIntoView({ block: 'nearest' });
      }
    };
    place(this.advance, 'advance-run');
    place(this.main, 'main-run');
  }
}
