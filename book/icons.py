"""The theme's icons without its 1.56 MB icon script (``book/build.py`` runs this on the site).

pydata-sphinx-theme loads Font Awesome's whole "SVG with JavaScript" bundle
(``_static/scripts/fontawesome.js``: every icon of three packs, 1.56 MB, on every page) to draw
the twenty or so icons the site shows (``<i class="fa-solid fa-bars">``). ``subset`` reads that
bundle once, takes the outline of each icon the built pages (and the theme's scripts) name, and
writes them as a small stylesheet, ``_static/icons.css``: each icon a CSS mask of its own SVG
path, painted in the text's colour, so it follows the light and dark themes. The script is then
removed from every page and from the site. Font Awesome Free's icons are CC BY 4.0 (its licence
file stays beside the stylesheet).
"""

import re
import shutil
import urllib.parse
from pathlib import Path

SCRIPT = "_static/scripts/fontawesome.js"
CSS = "_static/icons.css"
# The packs of the bundle, in the order it defines them; each starts with "var b={<its first icon>".
PACKS = (("brands", '"square-github"'), ("regular", '"square-minus"'), ("solid", "0:"))
STYLE_CLASSES = {"fab": "brands", "fa-brands": "brands", "far": "regular",
                 "fa-regular": "regular", "fas": "solid", "fa-solid": "solid"}
# Icons the theme's scripts add to pages after loading (the search dialog's close button).
SCRIPTED = {("solid", "xmark")}
_TAG = re.compile(r'<script[^>]*src="[^"]*fontawesome\.js[^"]*"[^>]*>\s*</script>\s*'
                  r'|<link[^>]*href="[^"]*fontawesome\.js[^"]*"[^>]*>\s*')
_CLASS = re.compile(r'class="([^"]*\bfa-[^"]*)"')
# Helper classes of Font Awesome, not icons.
_NOT_ICONS = {"fa-lg", "fa-fw", "fa-xs", "fa-sm", "fa-xl", "fa-2x", "fa-brands", "fa-solid",
              "fa-regular"}


def _packs(bundle: str) -> dict[str, str]:
    starts = [bundle.index("var b={" + first) for _, first in PACKS]
    ends = [*starts[1:], len(bundle)]
    return {name: bundle[a:b] for (name, _), a, b in zip(PACKS, starts, ends, strict=True)}


def outline(pack: str, name: str) -> tuple[int, int, str]:
    """An icon's width, height and SVG path in one pack's text of the bundle.

    >>> outline('var b={bars:[448,512,["navicon"],"f0c9","M0 96L1 2"],"a-b":[1,2,[],"x","M"]}',
    ...         "bars")
    (448, 512, 'M0 96L1 2')
    >>> outline('var b={"a-b":[1,2,[],"x","M3"]}', "a-b")
    (1, 2, 'M3')
    >>> outline('var b={pencil:[5,6,[9999,"pencil-alt"],"f303","M4"]}', "pencil-alt")
    (5, 6, 'M4')
    """
    key = name if re.fullmatch(r"[a-z_$][\w$]*", name) else f'"{name}"'
    found = re.search(r"[{,]" + re.escape(key) + r':\[(\d+),(\d+),\[[^\]]*\],"[^"]*","([^"]+)"\]',
                      pack)
    if not found:  # an older name, listed among an icon's aliases ("pencil-alt" of "pencil")
        found = re.search(r'[{,]"?[\w-]+"?:\[(\d+),(\d+),\[[^\]]*"' + re.escape(name)
                          + r'"[^\]]*\],"[^"]*","([^"]+)"\]', pack)
    if not found:
        raise KeyError(name)
    return int(found.group(1)), int(found.group(2)), found.group(3)


def used_icons(pages: list[Path]) -> set[tuple[str, str]]:
    """The (pack, icon) pairs the pages' class attributes name."""
    used = set(SCRIPTED)
    for page in pages:
        for classes in _CLASS.findall(page.read_text(encoding="utf-8")):
            words = classes.split()
            pack = next((STYLE_CLASSES[w] for w in words if w in STYLE_CLASSES), "solid")
            used |= {(pack, w[3:]) for w in words
                     if w.startswith("fa-") and w not in _NOT_ICONS}
    return used


def stylesheet(icons: dict[tuple[str, str], tuple[int, int, str]]) -> str:
    """The CSS that draws each icon as a mask of its outline."""
    rules = ["/* Font Awesome Free icons (CC BY 4.0, https://fontawesome.com/license/free), the",
             "   ones this site uses, as CSS masks (book/icons.py). */",
             ":is(.fa, .fas, .far, .fab, .fa-solid, .fa-regular, .fa-brands)::before { content: ''; display: inline-block; width: 1em; "
             "height: 1em; vertical-align: -0.125em; background-color: currentColor; "
             "mask: var(--fa-icon) center / contain no-repeat; "
             "-webkit-mask: var(--fa-icon) center / contain no-repeat; }",
             ":is(.fa, .fas, .far, .fab, .fa-solid, .fa-regular, .fa-brands) "
             "{ font-family: inherit; }  /* no download of the theme's icon fonts */",
             ".fa-lg { font-size: 1.25em; line-height: 0.05em; }",
             ".fa-fw { display: inline-block; width: 1.25em; text-align: center; }"]
    for (pack, name), (width, height, path) in sorted(icons.items()):
        svg = (f"<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 {width} {height}'>"
               f"<path d='{path}'/></svg>")
        data = "data:image/svg+xml," + urllib.parse.quote(svg, safe=" /=:'<>,.-")
        style = {"brands": ".fab, .fa-brands", "regular": ".far, .fa-regular"}.get(pack)
        selector = (f":is({style}).fa-{name}" if style else
                    f".fa-{name}:not(.fab, .fa-brands, .far, .fa-regular)")
        rules.append(f'{selector}::before {{ --fa-icon: url("{data}"); '
                     f"width: {width / height:.4g}em; }}")
    return "\n".join(rules) + "\n"


def subset(site: Path) -> int:
    """Replace the icon script of the built ``site`` by ``icons.css``; the icons drawn."""
    script = site / SCRIPT
    pages = sorted(site.rglob("*.html"))
    packs = _packs(script.read_text(encoding="utf-8"))
    icons = {}
    for pack, name in used_icons(pages):
        try:
            icons[(pack, name)] = outline(packs[pack], name)
        except KeyError:
            raise SystemExit(f"book: icon fa-{name} ({pack}) is not in {SCRIPT}") from None
    (site / CSS).write_text(stylesheet(icons), encoding="utf-8")
    for page in pages:
        html = page.read_text(encoding="utf-8")
        depth = "../" * (len(page.relative_to(site).parts) - 1)
        link = f'<link rel="stylesheet" href="{depth}{CSS}" />\n'
        changed, count = _TAG.subn("", html)
        if count:
            changed = changed.replace("</head>", link + "</head>", 1)
            page.write_text(changed, encoding="utf-8")
    script.unlink()
    licence = script.with_name(script.name + ".LICENSE.txt")
    if licence.exists():
        shutil.move(licence, site / "_static" / "icons.LICENSE.txt")
    return len(icons)
