// The playground's code editor: CodeMirror 6 with JavaScript support, bundled by
// `cargo xtask web` (esbuild) into out/www/code-editor.js, which the page imports only when
// "your controller"'s editor is first opened.
import { EditorView, basicSetup } from 'codemirror';
import { javascript } from '@codemirror/lang-javascript';
import { setDiagnostics } from '@codemirror/lint';

/**
 * An editor in `parent` holding `doc`; `onChange(text)` after every edit. Returns
 * `{get, set, showError(line, column, message), clearError, focus, view}`.
 */
export function makeEditor(parent, doc, onChange) {
  const view = new EditorView({
    doc,
    parent,
    extensions: [
      basicSetup,
      javascript(),
      EditorView.updateListener.of((u) => { if (u.docChanged) onChange(u.state.doc.toString()); }),
    ],
  });
  const set = (text) => view.dispatch({ changes: { from: 0, to: view.state.doc.length, insert: text } });
  const showError = (line, column, message) => {
    const doc = view.state.doc;
    const l = doc.line(Math.max(1, Math.min(line, doc.lines)));
    const from = Math.min(l.from + Math.max(0, column - 1), l.to);
    view.dispatch(setDiagnostics(view.state, [{ from, to: Math.max(from, l.to), severity: 'error', message }]));
  };
  const clearError = () => view.dispatch(setDiagnostics(view.state, []));
  return { get: () => view.state.doc.toString(), set, showError, clearError, focus: () => view.focus(), view };
}
