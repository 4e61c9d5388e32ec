// @ts-check
// Messages to the reader: every error the page catches ends here, none is thrown on.

const box = () => document.getElementById('messages');

/** Shows `text` on top of the message list (`kind`: 'warn', 'error' or 'ok'); keeps the last six. */
export function say(text, kind = 'warn') {
  const b = box();
  if (!b) return;
  const d = document.createElement('div');
  d.className = kind;
  d.textContent = text;
  b.prepend(d);
  while (b.children.length > 6) b.lastChild.remove();
  if (kind === 'error') console.warn(text);
}

/** The readable text of a thrown value. */
export const errText = (e) => (e && e.message ? e.message : String(e));

/** Runs `f`; an exception becomes a message (prefixed by `what`) and `fallback` is returned. */
export function guard(what, f, fallback = undefined) {
  try {
    return f();
  } catch (e) {
    say(what ? `${what}: ${errText(e)}` : errText(e), 'error');
    return fallback;
  }
}
