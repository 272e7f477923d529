// The audit folds each claim's detail (a <details> element, sphinx-design's dropdown):
// a link to a claim, from its row or from another page, opens it and scrolls to it.
(function () {
  "use strict";
  function folded(el) {
    if (el.tagName === "DETAILS") return el;
    const next = el.nextElementSibling;
    if (next && next.tagName === "DETAILS") return next;
    return el.querySelector("details") || el.closest("details");
  }
  function openTarget() {
    const id = decodeURIComponent(window.location.hash.slice(1));
    const el = id && document.getElementById(id);
    if (!el) return;
    const details = folded(el);
    if (details && !details.open) {
      details.open = true;
      el.scrollIntoView();
    }
  }
  window.addEventListener("hashchange", openTarget);
  document.addEventListener("DOMContentLoaded", () => {
    openTarget();
    // a link to the claim already in the address opens it again once folded
    document.querySelectorAll('a[href^="#audit-"]').forEach((a) => {
      a.addEventListener("click", () => window.setTimeout(openTarget, 0));
    });
  });
})();
