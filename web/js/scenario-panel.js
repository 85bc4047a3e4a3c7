// Scenario panel: the preset list, the JSON editor with validation errors shown at the field they
// name, and the diagnostics. Validation runs on the server a moment after the user stops typing.

import { api } from './api.js';
import { showError } from './errors.js';
import { JsonEditor } from './editor.js';
import { formatJson } from './json-format.js';
import { lineOfPointer, lineOfSyntaxError, scanPointers } from './json-pointer.js';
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
    this.select.addEventListener('change', () => this.loadPreset(this.select.value));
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
    this.select.replaceChildren(...this.presets.map((p) => {
      const o = new Option(`${p.name}${p.kind === 'sweep' ? ' (sweep)' : ''} — ${p.title || ''}`, p.name);
      return o;
    }));
    const initial = this.presets.find((p) => p.name === 'paper-fig6') || this.presets[0];
    if (initial) {
      this.select.value = initial.name;
      await this.loadPreset(initial.name);
    }
  }

  async loadPreset(name) {
    if (!name) return;
    try {
      const preset = await api.preset(name);
      // A preset may come as the file itself or wrapped as {name, title, kind, scenario|sweep}.
      const body = preset && preset.version === undefined && preset.kind === undefined && preset.scenario && typeof preset.scenario === 'object'
        ? preset.scenario : preset;
      this.editor.text = formatJson(body);
      this.loadedText = this.editor.text;
      this.editedMark.hidden = true;
      await this.validate(true);
    } catch (error) {
      showError(error, `Loading preset ${name}`);
    }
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
    let value;
    try {
      value = this.parsed();
    } catch {
      return; // text that is not JSON: the sliders are disabled for it anyway
    }
    if (value.kind === 'sweep') return;
    value.gains = { ...(value.gains || {}), ...params };
    this.editor.text = formatJson(value);
    this.editedMark.hidden = this.editor.text === this.loadedText;
    await this.validate(false);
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
    const errors = (diag.errors || []).map((e) => ({ ...e, line: value.kind === 'sweep' ? null : lineOfPointer(text, e.path, this.pointers(text)) }));
    this.showErrors(text, errors, diag.valid); // warnings are shown with the diagnostics
    renderDiagnostics(this.diagnosticsView, diag);
    this.onScenario(diag.valid ? scenario : null, diag, value, fromPreset);
    return diag;
  }

  revealFirstError() {
    const first = [...this.editor.badLines].sort((a, b) => a - b)[0];
    if (first) this.editor.revealLine(first);
  }

  pointers(text) {
    if (this.pointerText !== text) {
      this.pointerText = text;
      this.pointerMap = scanPointers(text);
    }
    return this.pointerMap;
  }

  showErrors(text, errors, valid = false) {
    this.editor.markLines(errors.map((e) => e.line).filter(Boolean));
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
