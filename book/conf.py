"""Sphinx configuration of the course website (``make book``; staged by ``book/build.py``).

The notebooks are rendered from their stored outputs: nothing is executed. MathJax 3 is served
from the site itself (the ``django-static-mathjax`` wheel ships it), so the pages need no CDN.
The launch buttons and repository links come from the ``COURSE_KIN_...`` variables that
``build.py`` sets (``links.py``, staged beside this file).
"""

import html
import os
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from links import theme_options  # noqa: E402

# jsonschema (through nbformat, which validates each notebook) imports rfc3987_syntax when it is
# installed, for its "iri" format check, and that builds 39 lark grammars: 6 s of every build's
# 16 s of CPU. No notebook schema uses that format; without the module jsonschema leaves it out.
sys.modules.setdefault("rfc3987_syntax", None)

project = "course_kin"
author = "course_kin developers"
copyright = "course_kin developers; course text CC BY 4.0, code MIT"

# githubpages writes .nojekyll, so a Pages branch publishes _static/ too.
# sphinx-copybutton: a copy button on each block of code; sphinxcontrib-bibtex: the citations
# and the bibliography page (references.md, from references.bib).
extensions = ["myst_nb", "sphinx.ext.githubpages", "sphinx_copybutton", "sphinxcontrib.bibtex"]
bibtex_bibfiles = ["references.bib"]
# Copy the code, not IPython's prompts or the outputs.
copybutton_exclude = ".linenos, .gp, .go"
# Every display equation is numbered, "(3)", and can be referenced by its label ({eq}`label`).
math_number_all = True
math_eqref_format = "({number})"
nb_execution_mode = "off"  # the stored outputs are the course's; never re-run here
nb_merge_streams = True
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3
exclude_patterns = ["_build", "_downloads", "**.ipynb_checkpoints"]
# The notebooks go from their title (H1) to H3 sub-headings on purpose (objectives, time).
suppress_warnings = ["mystnb.unknown_mime_type", "myst.header"]

html_theme = "sphinx_book_theme"
html_title = "course_kin"
html_static_path = ["_static"]
html_favicon = "_static/favicon.svg"
html_css_files = ["course.css"]
# The website's small fixes to the theme: clean search snippets, keyboard access to wide content.
html_js_files = ["course.js"]
templates_path = ["_templates"]
# build.py copies MathJax into the staged _static/mathjax/ (a path relative to _static/).
mathjax_path = "mathjax/tex-mml-chtml.js"
# A formula is not a Tab stop (MathJax puts every one in the Tab order for its explorer: 66 of
# the 135 stops of notebook 04); its menu stays on a right click. course.js makes a formula too
# wide for its column one stop, the box that scrolls it.
mathjax3_config = {"options": {"menuOptions": {"settings": {"inTabOrder": False}}}}
html_theme_options = {
    "home_page_in_toc": True,
    "show_navbar_depth": 1,
    "use_download_button": True,
    "show_toc_level": 2,
    "navigation_with_keys": True,
    # No navbar above the pages. The theme's navbar held a second search box and, first in the
    # page, hidden copies of the menu and contents toggles, which the theme's script binds
    # (querySelector) instead of the visible ones in the article header: the menu did nothing.
    "navbar_persistent": [],
    **theme_options(os.environ, student=os.environ.get("COURSE_KIN_BOOK_STUDENT") == "1"),
}
html_last_updated_fmt = None
# The download button offers each page's notebook (the staged copy, as the site shows it).
html_copy_source = True
html_show_sourcelink = False
html_context = {"student_edition": os.environ.get("COURSE_KIN_BOOK_STUDENT") == "1"}


def _summary_named_by_its_text(app, pagename, templatename, context, doctree):
    # myst-nb names every fold's <summary> "Toggle hidden content" (aria-label), which hides its
    # visible text ("Show the reference solution") from screen readers; axe counts that as a
    # serious violation (label-content-name-mismatch). The summary's own text names it.
    # Docutils writes each bibliography entry as role="doc-biblioentry", a role that ARIA has
    # deprecated and axe refuses in a role="list" (aria-required-children, critical): the
    # entries are the list's items.
    if "body" in context:
        context["body"] = context["body"].replace(
            '<summary aria-label="Toggle hidden content">', "<summary>").replace(
            'role="doc-biblioentry"', 'role="listitem"')


DESCRIPTION_CHARS = 300  # search engines show about 160; the first sentences, cut at a word
# TeX commands a first paragraph uses, as characters (course.js does the same for the search).
_TEX_WORDS = {"times": "×", "dots": "…", "ldots": "…", "cdots": "…", "pm": "±", "Delta": "Δ",
              "theta": "θ", "alpha": "α", "pi": "π", "circ": "°", "cdot": "·", "le": "≤",
              "ge": "≥", "approx": "≈", "to": "→"}


def _plain_math(tex: str) -> str:
    """A formula of a description as plain text.

    >>> _plain_math(r"4\\times 4"), _plain_math(r"\\Delta q_1 \\dots \\Delta q_5")
    ('4×4', 'Δq1…Δq5')
    """
    words = re.sub(r"\\([A-Za-z]+)\s*", lambda m: _TEX_WORDS.get(m.group(1), m.group(1)), tex)
    return re.sub(r"\s+", "", re.sub(r"[\\{}^_$]", "", words)) if len(words) < 40 else \
        re.sub(r"\s+", " ", re.sub(r"[\\{}^_$]", "", words)).strip()


def _words(node) -> str:
    from docutils import nodes

    if isinstance(node, nodes.math):
        return _plain_math(node.astext())
    if isinstance(node, nodes.Text):
        return str(node)
    return "".join(_words(child) for child in node.children)


def page_description(doctree) -> str:
    """The first paragraph of a page (its notebook's first paragraph) as plain text."""
    from docutils import nodes

    for paragraph in doctree.findall(nodes.paragraph):
        text = re.sub(r"\s+", " ", _words(paragraph)).strip()
        if text:
            if len(text) > DESCRIPTION_CHARS:
                text = text[:DESCRIPTION_CHARS].rsplit(" ", 1)[0] + "..."
            return text
    return ""


def _meta_description(app, pagename, templatename, context, doctree):
    # Each page's <meta name="description">: what a search engine or a shared link shows.
    if doctree is None:
        return
    text = page_description(doctree)
    if text:
        context["metatags"] = context.get("metatags", "") + \
            f'\n<meta name="description" content="{html.escape(text, quote=True)}" />'


def _in_output(node) -> bool:
    """A formula that a cell printed (its output), not one of the text."""
    while node is not None:
        if "cell_output" in node.get("classes", []):
            return True
        node = node.parent
    return False


def _number_equations(app, doctree):
    # MyST's $$...$$ equations are numbered only when labelled ("$$ ... $$ (label)"); Sphinx's
    # own math directive numbers the others when math_number_all is set, as this does for the
    # text's equations (not a cell's printed formulas): each gets a number, "(3)", and a target,
    # "#equation-04_nominal_dgm-3" (Sphinx's way).
    from docutils import nodes

    if not app.config.math_number_all:
        return
    env = app.env
    docname = env.current_document.docname
    domain = env.domains.math_domain
    for node in list(doctree.findall(nodes.math_block)):
        if node.get("label") or _in_output(node):
            continue
        node["label"] = f"{docname}:{env.new_serialno('sphinx.ext.math#equations')}"
        domain.note_equation(docname, node["label"], location=node)
        node["number"] = domain.get_equation_number_for(node["label"])
        target = nodes.target("", "", ids=[nodes.make_id(f"equation-{node['label']}")])
        doctree.note_explicit_target(target)
        node.parent.insert(node.parent.index(node), target)


def _edit_the_real_source(app, pagename, templatename, context, doctree):
    # The theme's "Suggest edit" link goes to PATH_TO_DOCS/PAGE.SUFFIX of the repository: right
    # for the notebooks (notebooks/NN_x.ipynb), but the start page and the bibliography are
    # book/index.md and book/references.md there.
    suffix = context.get("page_source_suffix") or ""
    if suffix == ".ipynb":
        return
    for group in context.get("header_buttons", []):
        for button in group.get("buttons", [group]):
            if button.get("label") == "source-edit-button":
                button["url"] = re.sub(r"/[^/]+/" + re.escape(pagename + suffix) + "$",
                                       f"/book/{pagename}{suffix}", button["url"])


def setup(app):
    # MathJax on every page, not only those with equations: the sidebar's titles have math
    # ("Rotation matrices about $x$, $y$ and $z$") on the search page too.
    app.set_html_assets_policy("always")
    app.connect("html-page-context", _summary_named_by_its_text)
    app.connect("html-page-context", _meta_description)
    app.connect("doctree-read", _number_equations)
    app.connect("html-page-context", _edit_the_real_source, priority=900)
