// The scenario editor: a plain textarea with a line-number gutter and a highlight layer under the
// text that marks the lines the validation errors name.

export class JsonEditor {
  constructor(container, onChange) {
    this.gutter = document.createElement('div');
    this.gutter.className = 'editor-gutter';
    const body = document.createElement('div');
    body.className = 'editor-body';
    this.highlights = document.createElement('div');
    this.highlights.className = 'editor-highlights';
    this.textarea = document.createElement('textarea');
    this.textarea.spellcheck = false;
    this.textarea.setAttribute('aria-label', 'Scenario JSON');
    this.textarea.id = 'scenario-text';
    body.append(this.highlights, this.textarea);
    container.append(this.gutter, body);
    this.badLines = new Set();
    this.lineHeight = 16;
    this.padTop = 4;
    this.textarea.addEventListener('input', () => {
      this.renderGutter();
      onChange(this.text);
    });
    this.textarea.addEventListener('scroll', () => this.syncScroll());
    this.textarea.addEventListener('keydown', (e) => {
      if (e.key === 'Tab') {
        e.preventDefault();
        document.execCommand('insertText', false, '  ');
      }
    });
    this.renderGutter();
  }

  get text() { return this.textarea.value; }

  set text(value) {
    this.textarea.value = value;
    this.textarea.scrollTop = 0;
    this.renderGutter();
  }

  renderGutter() {
    const count = this.text.split('\n').length;
    if (count !== this.lineCount || this.gutterDirty) {
      this.lineCount = count;
      this.gutterDirty = false;
      const parts = [];
      for (let k = 1; k <= count; k++) parts.push(this.badLines.has(k) ? `<span class="bad">${k}</span>` : String(k));
      this.gutter.innerHTML = parts.join('\n');
    }
    this.syncScroll();
  }

  syncScroll() {
    const top = this.textarea.scrollTop;
    this.gutter.scrollTop = top;
    this.highlights.style.transform = `translateY(${-top}px)`;
  }

  // lines: 1-based line numbers to mark.
  markLines(lines) {
    this.badLines = new Set(lines);
    this.gutterDirty = true;
    this.highlights.replaceChildren(...[...this.badLines].map((line) => {
      const bar = document.createElement('div');
      bar.style.top = `${this.padTop + (line - 1) * this.lineHeight}px`;
      bar.dataset.line = String(line);
      return bar;
    }));
    this.renderGutter();
  }

  revealLine(line) {
    const top = this.padTop + (line - 1) * this.lineHeight;
    const view = this.textarea.clientHeight;
    this.textarea.scrollTop = Math.max(0, top - view / 3);
    const lines = this.text.split('\n');
    let offset = 0;
    for (let k = 0; k < line - 1 && k < lines.length; k++) offset += lines[k].length + 1;
    this.textarea.focus({ preventScroll: true });
    this.textarea.setSelectionRange(offset, offset + (lines[line - 1] || '').length);
    this.textarea.scrollTop = Math.max(0, top - view / 3);
    this.syncScroll();
  }
}
