// @ts-check
// "What is redirected walking": a short panel for a first visit (dismissed for good with
// "got it", kept in localStorage; the header's "?" shows it again). Each point names the live
// view that shows it and lights that view up while the pointer is on the point.
import { $ } from './dom.js';

const SEEN = 'rdw.introSeen';

function seen() {
  try { return localStorage.getItem(SEEN) === '1'; } catch (_) { return false; }
}

export function showIntro(on = true) {
  $('intro').hidden = !on;
}

export function wireIntro() {
  showIntro(!seen());
  $('intro-close').onclick = () => {
    showIntro(false);
    try { localStorage.setItem(SEEN, '1'); } catch (_) { /* storage off: shown again next time */ }
  };
  $('intro-open').onclick = () => showIntro(true);
  for (const li of /** @type {NodeListOf<HTMLElement>} */ (document.querySelectorAll('#intro [data-lit]'))) {
    const ids = li.dataset.lit.split(' ');
    const set = (on) => { for (const id of ids) $(id)?.classList.toggle('lit', on); };
    li.addEventListener('mouseenter', () => set(true));
    li.addEventListener('mouseleave', () => set(false));
  }
}
