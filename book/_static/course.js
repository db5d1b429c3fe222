/* The course website's small fixes to the theme, on every page (conf.py's html_js_files).

   1. Search snippets. Sphinx's search (searchtools.js) cuts each result's snippet out of the
      text of the page's [role=main], which with this theme also holds the page's buttons (the
      theme switcher's "System Settings Light Dark"), the table of contents written for printing,
      and every formula as raw TeX ("\(\pm 0.01°\)"). Before Sphinx reads a page, those parts
      are taken out and each formula is written as plain text ("± 0.01°").
   2. Keyboard access to wide content. A formula or table wider than its column scrolls in its
      own box (course.css); such a box gets tabindex=0 so that it can be reached and scrolled
      with the keyboard (the theme does this for code and outputs only): one Tab stop per box,
      and no other formula is one (conf.py keeps MathJax's own formulas out of the Tab order).
      An inline formula wider than its line is marked .course-wide, which makes it such a box.
   3. The drawers (the menu and the page's contents, dialogs on a narrow screen) close when a
      link in them is followed: a link to a section of the same page left the drawer open
      over the section it had just scrolled to. */
(() => {
  "use strict";

  // --- 1. search snippets --------------------------------------------------------------------
  const NOT_TEXT = [".bd-header-article", "#jb-print-docs-body", ".bd-sidebar-secondary",
                    ".prev-next-footer", ".prev-next-area", ".bd-footer-article", ".headerlink",
                    "script", "style"].join(", ");
  const SYMBOLS = {
    alpha: "α", beta: "β", gamma: "γ", delta: "δ", epsilon: "ε", varepsilon: "ε", zeta: "ζ",
    eta: "η", theta: "θ", kappa: "κ", lambda: "λ", mu: "μ", nu: "ν", xi: "ξ", pi: "π", rho: "ρ",
    sigma: "σ", tau: "τ", phi: "φ", varphi: "φ", chi: "χ", psi: "ψ", omega: "ω",
    Gamma: "Γ", Delta: "Δ", Theta: "Θ", Lambda: "Λ", Xi: "Ξ", Pi: "Π", Sigma: "Σ", Phi: "Φ",
    Psi: "Ψ", Omega: "Ω", pm: "±", mp: "∓", times: "×", cdot: "·", cdots: "…", ldots: "…",
    dots: "…", circ: "°", le: "≤", leq: "≤", ge: "≥", geq: "≥", ne: "≠", neq: "≠",
    approx: "≈", sim: "~", to: "→", rightarrow: "→", mapsto: "↦", infty: "∞", partial: "∂",
    nabla: "∇", sum: "Σ", prod: "Π", int: "∫", in: "∈", sqrt: "√", top: "ᵀ", perp: "⊥",
  };

  /* A formula's TeX as plain text: "\Delta q_{1} \pm 0.01^\circ" -> "Δq_1 ± 0.01°"; a matrix
     (or any environment with rows) becomes "[matrix]". */
  const texToText = (tex) => {
    let s = tex.trim().replace(/^\\[([]|\\[)\]]$/g, "").replace(/^\$+|\$+$/g, "");
    s = s.replace(/\\\{/g, "\u0001").replace(/\\\}/g, "\u0002");  // literal braces, kept
    s = s.replace(/\\begin\{(\w*matrix\*?|array)\}[\s\S]*?\\end\{\1\}/g, "[matrix]");
    s = s.replace(/\\(begin|end)\{[^}]*\}/g, " ");
    s = s.replace(/\\sqrt\s*\{([^{}]*)\}/g, "√($1)");
    for (let i = 0; i < 3; i++) {  // nested fractions, from the inside out
      s = s.replace(/\\[dt]?frac\s*\{([^{}]*)\}\s*\{([^{}]*)\}/g, "($1)/($2)");
    }
    // Spacing first, so that "\quad\text{for}" does not become the command "\quadfor".
    s = s.replace(/\\\\/g, "; ").replace(/&/g, " ");
    s = s.replace(/\\[,;:!> ]|\\q?quad(?![a-zA-Z])|~/g, " ");
    s = s.replace(/\\(?:vec|hat|bar|tilde|dot|ddot)(?![a-zA-Z])\s*(?=[^{\s])/g, "");
    s = s.replace(/\\(?:text|mathrm|mathbf|mathit|mathsf|mathtt|mathcal|operatorname|boldsymbol|bm|vec|hat|bar|overline|tilde|dot|ddot|underline)\s*\{([^{}]*)\}/g, "$1");
    s = s.replace(/\^\s*\{?\\circ\}?/g, "°");
    s = s.replace(/\\(?:left|right|big|Big|bigg|Bigg)(?=[^a-zA-Z])/g, "");
    s = s.replace(/\\(?:displaystyle|textstyle|limits|nolimits)(?![a-zA-Z])/g, "");
    s = s.replace(/\\([%$#_|])/g, "$1");
    s = s.replace(/\\([a-zA-Z]+)/g, (_, name) => SYMBOLS[name] !== undefined ? SYMBOLS[name] : name);
    s = s.replace(/[{}]/g, "").replace(/\\/g, "");
    s = s.replace(/\u0001/g, "{").replace(/\u0002/g, "}");
    return s.replace(/\s+/g, " ").trim();
  };

  const wrapSearch = () => {
    if (typeof Search === "undefined" || !Search.htmlToText || Search.htmlToText.courseKin) {
      return;
    }
    const original = Search.htmlToText;
    const cleaned = (htmlString, anchor) => {
      const doc = new DOMParser().parseFromString(htmlString, "text/html");
      doc.querySelectorAll(NOT_TEXT).forEach((el) => el.remove());
      doc.querySelectorAll(".math").forEach((el) => { el.textContent = ` ${texToText(el.textContent)} `; });
      return original(doc.documentElement.outerHTML, anchor);
    };
    cleaned.courseKin = true;
    Search.htmlToText = cleaned;
  };

  // --- 2. keyboard access to wide content --------------------------------------------------
  const SCROLLERS = [".bd-article mjx-container[display='true']", ".bd-article span.math",
                     ".bd-article .pst-scrollable-table-container"].join(", ");
  const markWideInline = () => {
    document.querySelectorAll(".bd-article span.math").forEach((el) => {
      const formula = el.querySelector("mjx-container");
      const line = el.parentElement && el.parentElement.closest("p, li, td, th, dd, div");
      if (!formula || !line) { return; }
      el.classList.remove("course-wide");
      const right = line.getBoundingClientRect().left + line.clientLeft + line.clientWidth;
      if (formula.getBoundingClientRect().right > right + 1) { el.classList.add("course-wide"); }
    });
  };
  const tabStops = () => {
    markWideInline();
    document.querySelectorAll(SCROLLERS).forEach((el) => {
      // An inline formula (not .course-wide) has no box: its clientWidth is 0, never a stop.
      const box = !el.matches("span.math") || el.classList.contains("course-wide");
      if (box && el.scrollWidth > el.clientWidth + 1) {
        if (!el.hasAttribute("tabindex")) { el.setAttribute("tabindex", "0"); }
      } else if (el.getAttribute("tabindex") === "0" && el.matches("span.math, div")) {
        el.removeAttribute("tabindex");
      }
    });
  };

  // --- 3. the drawers close when a link in them is followed ----------------------------------
  document.addEventListener("click", (event) => {
    const link = event.target.closest && event.target.closest("dialog a[href]");
    const drawer = link && link.closest("dialog[open]");
    if (drawer && drawer.id !== "pst-search-dialog") { drawer.close(); }
  });

  wrapSearch();
  document.addEventListener("DOMContentLoaded", wrapSearch);
  // After the load event MathJax exists (its script is loaded by then); the boxes are known
  // once it has typeset the page.
  window.addEventListener("load", () => {
    const typeset = window.MathJax && MathJax.startup && MathJax.startup.promise;
    (typeset || Promise.resolve()).then(tabStops);
    window.addEventListener("resize", tabStops);
  });
})();
