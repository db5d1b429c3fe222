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
      over the section it had just scrolled to.
   4. A table header that is only a formula is named by the formula in words (see below).
   5. On printing, a formula or table wider than the page is shrunk to fit it (course.css
      wraps the code and drops the scroll boxes' shadows). */
(() => {
  "use strict";

  // --- 1. search snippets --------------------------------------------------------------------
  // Not prose: the page's buttons and navigation, and the notebooks' code and its outputs (a
  // snippet cut from them was a dump of code).
  const NOT_TEXT = [".bd-header-article", "#jb-print-docs-body", ".bd-sidebar-secondary",
                    ".prev-next-footer", ".prev-next-area", ".bd-footer-article", ".headerlink",
                    "div.cell_input", "div.cell_output", "div.highlight", "pre", "script",
                    "style"].join(", ");
  const SYMBOLS = {
    alpha: "α", beta: "β", gamma: "γ", delta: "δ", epsilon: "ε", varepsilon: "ε", zeta: "ζ",
    eta: "η", theta: "θ", kappa: "κ", lambda: "λ", mu: "μ", nu: "ν", xi: "ξ", pi: "π", rho: "ρ",
    sigma: "σ", tau: "τ", phi: "φ", varphi: "φ", chi: "χ", psi: "ψ", omega: "ω",
    Gamma: "Γ", Delta: "Δ", Theta: "Θ", Lambda: "Λ", Xi: "Ξ", Pi: "Π", Sigma: "Σ", Phi: "Φ",
    Psi: "Ψ", Omega: "Ω", pm: "±", mp: "∓", times: "×", cdot: "·", cdots: "…", ldots: "…",
    dots: "…", circ: "°", le: "≤", leq: "≤", ge: "≥", geq: "≥", ne: "≠", neq: "≠",
    approx: "≈", sim: "~", to: "→", rightarrow: "→", mapsto: "↦", infty: "∞", partial: "∂",
    nabla: "∇", sum: "Σ", prod: "Π", int: "∫", in: "∈", sqrt: "√", top: "ᵀ", perp: "⊥",
    lVert: "‖", rVert: "‖", Vert: "‖", lvert: "|", rvert: "|", vert: "|", mid: "|",
    langle: "⟨", rangle: "⟩", ell: "ℓ", ast: "*", star: "*", prime: "′", equiv: "≡",
    propto: "∝", forall: "∀", exists: "∃", cup: "∪", cap: "∩", subset: "⊂", leftarrow: "←",
    Rightarrow: "⇒", iff: "⇔", lfloor: "⌊", rfloor: "⌋", lceil: "⌈", rceil: "⌉",
  };
  const SUPER = {"0": "⁰", "1": "¹", "2": "²", "3": "³", "4": "⁴", "5": "⁵", "6": "⁶", "7": "⁷",
                 "8": "⁸", "9": "⁹", "+": "⁺", "-": "⁻", "T": "ᵀ", "n": "ⁿ", "i": "ⁱ", "*": "*",
                 "′": "′", "ᵀ": "ᵀ", "°": "°"};
  const SUB = {"0": "₀", "1": "₁", "2": "₂", "3": "₃", "4": "₄", "5": "₅", "6": "₆", "7": "₇",
               "8": "₈", "9": "₉", "+": "₊", "-": "₋", "i": "ᵢ", "j": "ⱼ", "k": "ₖ", "n": "ₙ",
               "x": "ₓ"};
  // "x^{-1}" -> "x⁻¹", "q_i" -> "qᵢ"; what has no such character keeps its letters ("p_{nom}"
  // -> "p nom").
  const scripts = (s) => s.replace(/([\^_])\s*(\{([^{}]*)\}|\S)/g, (_, mark, all, inner) => {
    const body = inner !== undefined ? inner.trim() : all;
    const table = mark === "^" ? SUPER : SUB;
    const chars = Array.from(body);
    return chars.every((c) => table[c]) ? chars.map((c) => table[c]).join("") : ` ${body}`;
  });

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
    s = s.replace(/\\(?:text|mathrm|mathbf|mathbb|mathfrak|mathit|mathsf|mathtt|mathcal|operatorname|boldsymbol|bm|vec|hat|bar|overline|tilde|dot|ddot|underline)\s*\{([^{}]*)\}/g, "$1");
    s = s.replace(/\^\s*\{?\\circ\}?/g, "°");
    s = s.replace(/\\(?:left|right|big|Big|bigg|Bigg)(?=[^a-zA-Z])/g, "");
    s = s.replace(/\\(?:displaystyle|textstyle|limits|nolimits)(?![a-zA-Z])/g, "");
    s = s.replace(/\\([%$#_|])/g, "$1");
    s = s.replace(/\\([a-zA-Z]+)/g, (_, name) => SYMBOLS[name] !== undefined ? SYMBOLS[name] : name);
    s = scripts(s);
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
      return original(doc.documentElement.outerHTML, anchor).replace(/\s+/g, " ").trim();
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

  // --- 4. a table header that is only a formula ("$d$") gets the formula as words -----------
  // MathJax draws its glyphs with CSS, so such a header had no text for screen readers (axe:
  // empty-table-header); a visually hidden copy of the formula as plain text names it.
  const nameMathHeaders = () => {
    const doc = window.MathJax && MathJax.startup && MathJax.startup.document;
    if (!doc || !doc.getMathItemsWithin) { return; }
    document.querySelectorAll(".bd-article th").forEach((th) => {
      const words = th.cloneNode(true);
      words.querySelectorAll("mjx-container, .math").forEach((el) => el.remove());
      if (words.textContent.trim() || !th.querySelector("mjx-container")) { return; }
      const said = doc.getMathItemsWithin(th).map((item) => texToText(item.math)).join(" ");
      if (!said) { return; }
      const span = th.appendChild(document.createElement("span"));
      span.className = "visually-hidden";
      span.textContent = said;
    });
  };

  // --- 3. the drawers close when a link in them is followed ----------------------------------
  document.addEventListener("click", (event) => {
    const link = event.target.closest && event.target.closest("dialog a[href]");
    const drawer = link && link.closest("dialog[open]");
    if (drawer && drawer.id !== "pst-search-dialog") { drawer.close(); }
  });

  // --- 5. printing: what is wider than the page is shrunk to fit it -------------------------
  const PRINT_FIT = [".bd-article mjx-container[display='true']", ".bd-article span.math.course-wide",
                     ".bd-article .pst-scrollable-table-container"].join(", ");
  const fitToPage = () => {
    document.querySelectorAll(PRINT_FIT).forEach((el) => {
      el.style.zoom = "";
      const inner = el.matches("span.math") ? el.firstElementChild : el;
      const room = (el.parentElement || el).clientWidth;
      const wide = Math.max(inner.scrollWidth, inner.getBoundingClientRect().width);
      if (room > 0 && wide > room + 1) { el.style.zoom = String(Math.floor(1000 * room / wide) / 1000); }
    });
  };
  const unfit = () => document.querySelectorAll(PRINT_FIT).forEach((el) => { el.style.zoom = ""; });
  window.addEventListener("beforeprint", fitToPage);
  window.addEventListener("afterprint", unfit);
  window.matchMedia("print").addEventListener("change", (m) => (m.matches ? fitToPage() : unfit()));

  wrapSearch();
  document.addEventListener("DOMContentLoaded", wrapSearch);
  // After the load event MathJax exists (its script is loaded by then); the boxes are known
  // once it has typeset the page.
  window.addEventListener("load", () => {
    const typeset = window.MathJax && MathJax.startup && MathJax.startup.promise;
    (typeset || Promise.resolve()).then(() => { nameMathHeaders(); tabStops(); });
    window.addEventListener("resize", tabStops);
  });
})();
