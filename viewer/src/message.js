// The page's visible message: frame errors, fetch failures, no WebGL. The page never goes blank on an error:
// the last good picture stays and this element says what went wrong.

const element = () => document.getElementById('message');

/** Shows `text` (kind "error" or "info") until cleared. */
export function showMessage(text, kind = 'error') {
  const el = element();
  if (!el) return;
  el.textContent = text;
  el.dataset.kind = kind;
  el.hidden = false;
}

/** Hides the message if it is of `kind` (any kind when omitted). */
export function clearMessage(kind) {
  const el = element();
  if (!el || el.hidden) return;
  if (kind && el.dataset.kind !== kind) return;
  el.hidden = true;
  el.textContent = '';
}

/** A fatal error: the page cannot show the bake at all. Replaces the loading note with the message. */
export function showFatal(text) {
  const loading = document.getElementById('loading');
  if (loading) loading.hidden = true;
  showMessage(text, 'fatal');
  document.body.classList.add('fatal');
}
