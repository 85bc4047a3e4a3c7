// The scenario editor: CodeMirror 6 (from npm, loaded through the import map in index.html) in
// JSON mode with line numbers, line wrap, bracket matching, undo history, the server's
// validation errors underlined at the field their JSON pointer names (lint diagnostics), and
// completion and hover help from the scenario's JSON Schema (schema-help.js).

import { EditorView, keymap, lineNumbers, highlightActiveLine, drawSelection } from '@codemirror/view';
import { EditorState } from '@codemirror/state';
import { defaultKeymap, history, historyKeymap, indentWithTab } from '@codemirror/commands';
import { json } from '@codemirror/lang-json';
import { syntaxHighlighting, defaultHighlightStyle, bracketMatching, indentOnInput } from '@codemirror/language';
import { setDiagnostics, lintGutter } from '@codemirror/lint';
import { autocompletion, closeBrackets, closeBracketsKeymap, completionKeymap } from '@codemirror/autocomplete';
import { schemaCompletion, schemaHover } from './schema-help.js';

export class JsonEditor {
  constructor(container, onChange) {
    this.badLines = new Set();
    this.silent = false; // text set by the page, not typed: no onChange
    this.view = new EditorView({
      parent: container,
      state: EditorState.create({
        doc: '',
        extensions: [
          lineNumbers(),
          history(),
          drawSelection(),
          highlightActiveLine(),
          indentOnInput(),
          bracketMatching(),
          closeBrackets(),
          json(),
          syntaxHighlighting(defaultHighlightStyle, { fallback: true }),
          EditorView.lineWrapping,
          lintGutter(),
          autocompletion({ override: [schemaCompletion] }),
          schemaHover,
          keymap.of([...closeBracketsKeymap, ...defaultKeymap, ...historyKeymap, ...completionKeymap, indentWithTab]),
          EditorView.contentAttributes.of({ 'aria-label': 'Scenario JSON', id: 'scenario-text' }),
          EditorView.updateListener.of((update) => {
            if (update.docChanged && !this.silent) onChange(this.text);
          }),
        ],
      }),
    });
  }

  get text() { return this.view.state.doc.toString(); }

  // Replaces the whole text (a preset, a stored run's scenario): starts a fresh view of it.
  set text(value) {
    this.silent = true;
    this.view.dispatch({ changes: { from: 0, to: this.view.state.doc.length, insert: value }, selection: { anchor: 0 }, scrollIntoView: true });
    this.silent = false;
  }

  // Edits in place (a slider, the form): only [from, to) changes, the rest of the text and
  // its layout stay as the user wrote them; undo takes it back.
  replace(changes) {
    this.silent = true;
    this.view.dispatch({ changes });
    this.silent = false;
  }

  // errors: [{from, to, message}] in document offsets; underlined, with the message on hover.
  markErrors(errors) {
    const doc = this.view.state.doc;
    const clamp = (v) => Math.max(0, Math.min(v, doc.length));
    this.badLines = new Set(errors.map((e) => doc.lineAt(clamp(e.from)).number));
    const diagnostics = errors.map((e) => {
      const from = clamp(e.from);
      let to = clamp(e.to);
      if (to <= from) to = Math.min(doc.length, doc.lineAt(from).to);
      return { from, to: Math.max(to, from), severity: 'error', message: e.message, source: e.path || 'JSON' };
    });
    this.view.dispatch(setDiagnostics(this.view.state, diagnostics));
  }

  revealLine(line) {
    const doc = this.view.state.doc;
    const l = doc.line(Math.max(1, Math.min(line, doc.lines)));
    this.view.dispatch({ selection: { anchor: l.from, head: l.to }, effects: EditorView.scrollIntoView(l.from, { y: 'center' }) });
    this.view.focus();
  }
}
