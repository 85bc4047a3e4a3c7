// Scenario panel: the preset list, the JSON editor with validation errors shown at the field they
// name, and the diagnostics. Validation runs on the server a moment after the user stops typing.

import { api } from './api.js';
import { showError, showSuccess } from './errors.js';
import { JsonEditor } from './editor.js';
import { formatJson } from './json-format.js';
import { lineOfPointer, lineOfSyntaxError, scanPointers } from './json-pointer.js';
import { inPlaceEdits } from './json-edit.js';
import { renderDiagnostics } from './diagnostics.js';

export class ScenarioPanel {
  constructor({ onScenario }) {
    this.select = document.getElementById('preset-select');
    this.validation = document.getElementById('validation');
    this.diagnosticsView = document.getElementById('diagnostics');
    this.onScenario = onScenario; // (scenario or null when invalid, diagnostics, editor value)
    this.editedMark = document.getElementById('preset-edited');
    this.loadedText = null;
    this.editor = new JsonEditor(document.getElementById('editor'), () => {
      this.editedMark.hidden = this.editor.text === this.loadedText;
      this.scheduleValidate();
    });
    this.presets = [];
    this.diagnostics = null;
    this.validSeq = 0;
    this.select.addEventListener('change', () => {
      const saved = /^saved:(\d+)$/.exec(this.select.value);
      if (saved) this.loadSaved(Number(saved[1])); else this.loadPreset(this.select.value);
    });
    document.getElementById('save-button').addEventListener('click', () => this.save());
    document.getElementById('validate-button').addEventListener('click', async () => {
      await this.validate(false);
      this.revealFirstError();
    });
  }

  async loadPresets() {
    try {
      this.presets = await api.presets();
    } catch (error) {
      showError(error, 'Loading presets');
      this.select.replaceChildren(new Option('(presets unavailable)', ''));
      return;
    }
    const group = document.createElement('optgroup');
    group.label = 'Presets';
    group.append(...this.presets.map((p) => new Option(`${p.name}${p.kind === 'sweep' ? ' (sweep)' : ''} — ${p.title || ''}`, p.name)));
    this.savedGroup = document.createElement('optgroup');
    this.savedGroup.label = 'Saved';
    this.savedGroup.id = 'saved-scenarios';
    this.select.replaceChildren(group, this.savedGroup);
    this.loadSavedList();
    const initial = this.presets.find((p) => p.name === 'paper-fig6') || this.presets[0];
    if (initial) {
      this.select.value = initial.name;
      // Not the user's pick: a run opened meanwhile (a #run=ID link) stays on screen.
      await this.loadPreset(initial.name, false);
    }
  }

  // picked: the user chose it (a run on screen then makes way for the new set-up).
  async loadPreset(name, picked = true) {
    if (!name) return;
    try {
      const preset = await api.preset(name);
      // A preset may come as the file itself or wrapped as {name, title, kind, scenario|sweep}.
      const body = preset && preset.version === undefined && preset.kind === undefined && preset.scenario && typeof preset.scenario === 'object'
        ? preset.scenario : preset;
      this.editor.text = formatJson(body);
      this.loadedText = this.editor.text;
      this.editedMark.hidden = true;
      await this.validate(picked);
    } catch (error) {
      showError(error, `Loading preset ${name}`);
    }
  }

  // The scenarios saved on the server (POST /api/scenarios), newest first, beside the presets.
  async loadSavedList(select = null) {
    let answer;
    try {
      answer = await api.scenarios();
    } catch (error) {
      showError(error, 'Loading the saved scenarios');
      return;
    }
    const list = answer.scenarios || [];
    this.savedGroup.replaceChildren(...list.map((s) => new Option(`${s.name} (saved #${s.id})`, `saved:${s.id}`)));
    if (!list.length) this.savedGroup.append(Object.assign(new Option('(none yet: press Save)', ''), { disabled: true }));
    if (select) this.select.value = `saved:${select}`;
  }

  async loadSaved(id) {
    try {
      const saved = await api.scenario(id);
      this.editor.text = formatJson(saved.scenario);
      this.loadedText = this.editor.text;
      this.editedMark.hidden = true;
      await this.validate(true);
    } catch (error) {
      showError(error, `Loading saved scenario #${id}`);
    }
  }

  // Saves the editor's scenario under its name; the server keeps only a valid one.
  async save() {
    let value;
    try {
      value = this.parsed();
    } catch (error) {
      showError(error, 'Saving the scenario');
      return null;
    }
    if (value.kind === 'sweep') {
      showError(new Error('a sweep is not a scenario: run it, or save its base scenario'), 'Saving the scenario');
      return null;
    }
    let created;
    try {
      created = await api.saveScenario(value, value.name || 'scenario');
    } catch (error) {
      showError(error, 'Saving the scenario');
      return null;
    }
    this.loadedText = this.editor.text;
    this.editedMark.hidden = true;
    await this.loadSavedList(created.id);
    showSuccess(`saved as #${created.id} (${created.name})`, 'Scenario');
    return created.id;
  }

  // Puts a scenario (e.g. a stored run's) into the editor; the preset list then shows its origin.
  async showScenarioText(scenario, origin) {
    this.editor.text = formatJson(scenario);
    this.loadedText = this.editor.text;
    const option = new Option(`(${origin}: ${scenario.name || 'scenario'})`, '');
    this.select.querySelector('option[value=""]')?.remove();
    this.select.prepend(option);
    this.select.value = '';
    this.editedMark.hidden = true;
    await this.validate(false);
  }

  // A gain slider moved outside a live run: the scenario's gains change in the editor.
  async setGains(params) {
    await this.setValues(Object.entries(params).map(([key, v]) => [`/gains/${key}`, v]));
  }

  // Writes values at JSON pointers into the text in place: an existing value's characters are
  // replaced, a missing member is added at the end of its object; nothing else of the text (its
  // layout, comments of spacing, order) changes. Returns false when the text is not JSON.
  async setValues(entries) {
    const text = this.editor.text;
    try {
      if (JSON.parse(text)?.kind === 'sweep') return false;
    } catch {
      return false; // text that is not JSON: the sliders are disabled for it anyway
    }
    const edits = inPlaceEdits(text, scanPointers(text).ranges, entries);
    if (!edits) return false;
    this.editor.replace(edits);
    this.editedMark.hidden = this.editor.text === this.loadedText;
    await this.validate(false);
    return true;
  }

  // The editor's content, parsed; throws a SyntaxError for text that is not JSON.
  parsed() {
    return JSON.parse(this.editor.text);
  }

  isSweep() {
    try {
      return this.parsed().kind === 'sweep';
    } catch {
      return false;
    }
  }

  // Gives the scenario object to run: a sweep's base scenario is fetched from its preset.
  async scenarioForRun() {
    const value = this.parsed();
    if (value.kind !== 'sweep') return value;
    if (typeof value.scenario === 'object') return value.scenario;
    const preset = await api.preset(value.scenario);
    return preset.version === undefined && preset.scenario ? preset.scenario : preset;
  }

  scheduleValidate() {
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.validate(), 450);
  }

  async validate(fromPreset = false) {
    clearTimeout(this.timer);
    const seq = ++this.validSeq;
    const text = this.editor.text;
    let value;
    try {
      value = JSON.parse(text);
    } catch (error) {
      const line = lineOfSyntaxError(text, error);
      this.showErrors(text, [{ path: null, message: `not valid JSON: ${error.message}`, line }]);
      this.onScenario(null, null, null);
      return null;
    }
    let diag;
    let scenario = value;
    try {
      if (value.kind === 'sweep') scenario = await this.scenarioForRun();
      diag = await api.validate(JSON.stringify(scenario));
    } catch (error) {
      if (seq === this.validSeq) showError(error, 'Validating the scenario');
      return null;
    }
    if (seq !== this.validSeq) return null; // a newer edit is being validated
    this.diagnostics = diag;
    // Errors of a sweep's base scenario name fields of that scenario, not of this text.
    const errors = (diag.errors || []).map((e) => ({ ...e, ...(value.kind === 'sweep' ? { line: null } : this.place(text, e.path)) }));
    this.showErrors(text, errors, diag.valid); // warnings are shown with the diagnostics
    renderDiagnostics(this.diagnosticsView, diag);
    this.onScenario(diag.valid ? scenario : null, diag, value, fromPreset);
    return diag;
  }

  // A stored run's diagnostics while it is on screen, named as such (the editor may hold
  // another scenario); the editor's next validation shows its own again.
  showRunDiagnostics(diag, label) {
    renderDiagnostics(this.diagnosticsView, diag, label);
  }

  revealFirstError() {
    const first = [...this.editor.badLines].sort((a, b) => a - b)[0];
    if (first) this.editor.revealLine(first);
  }

  // Where an error's pointer is in the text: its line, and the range to underline (the key and
  // a scalar value, or the key's line for an object; a missing field marks its parent's key).
  place(text, pointer) {
    const where = this.pointers(text);
    const line = lineOfPointer(text, pointer, where);
    let p = pointer || '';
    while (p && !where.ranges.has(p)) p = p.slice(0, p.lastIndexOf('/'));
    const r = where.ranges.get(p);
    if (!r) return { line, from: 0, to: 0 };
    const from = r.key ?? r.start;
    const scalar = !'{['.includes(text[r.start]);
    const lineEnd = text.indexOf('\n', from);
    const to = scalar ? r.end : (lineEnd < 0 ? text.length : lineEnd);
    return { line, from, to };
  }

  pointers(text) {
    if (this.pointerText !== text) {
      this.pointerText = text;
      this.pointerMap = scanPointers(text);
    }
    return this.pointerMap;
  }

  showErrors(text, errors, valid = false) {
    this.editor.markErrors(errors.filter((e) => e.line).map((e) => {
      if (e.from !== undefined) return { from: e.from, to: e.to, message: e.message, path: e.path };
      const at = text.split('\n').slice(0, e.line - 1).reduce((n, l) => n + l.length + 1, 0);
      return { from: at, to: at, message: e.message, path: e.path }; // a syntax error: its line
    }));
    this.validation.replaceChildren();
    if (!errors.length) {
      if (valid) {
        const ok = document.createElement('span');
        ok.className = 'ok';
        ok.textContent = '✓ scenario is valid';
        this.validation.append(ok);
      }
      return;
    }
    if (!valid) renderDiagnostics(this.diagnosticsView, null);
    const list = document.createElement('ul');
    for (const e of errors) {
      const li = document.createElement('li');
      li.className = 'validation-error';
      if (e.path) {
        const code = document.createElement('code');
        code.textContent = e.path;
        li.append(code, ': ');
      }
      li.append(e.message);
      if (e.line) {
        const line = document.createElement('span');
        line.className = 'line';
        line.textContent = `(line ${e.line})`;
        li.append(line);
        li.addEventListener('click', () => this.editor.revealLine(e.line));
      }
      list.append(li);
    }
    this.validation.append(list);
  }
}
