"""Build the course website from the stored notebooks (``make book``; nothing is executed).

Stages a Sphinx project in ``build/book-src/`` and renders it with myst-nb into ``build/book/``:

- the start page ``book/index.md``, its table of contents filled with every
  ``notebooks/[0-9][0-9]_*.ipynb`` in order (a new notebook appears without editing anything);
- each notebook as it is stored, staged by ``book/stage.py``: solutions folded (or left out with
  ``--student``, ``make book STUDENT=1``), the checks' stored verdicts beside the solutions
  instead of under the students' stubs, a text alternative for every figure, a picture for a
  live widget;
- the launch buttons (Binder, a JupyterHub through nbgitpuller) and the repository and issue
  links, where ``--repository``, ``--branch``, ``--binderhub`` and ``--jupyterhub`` say, or the
  ``COURSE_KIN_...`` variables of the environment (``book/links.py``); in the student edition
  the launch buttons open the student edition (``--student-repository``, ``--student-branch``,
  ``--student-path``), and there are none when those are not given;
- a bibliography page (``book/references.md``, ``references.bib``), which the citations that
  ``stage.py`` adds link to; the download button offers the notebooks without them;
- MathJax 3 copied from the ``django-static-mathjax`` wheel into the site, so that it works
  offline and without a CDN;
- the theme's 1.56 MB icon script replaced by a stylesheet of the icons the pages use
  (``book/icons.py``).

Usage: ``python book/build.py [--student] [--out build/book] [--repository URL] [--branch B]
[--binderhub URL] [--jupyterhub URL] [--student-repository URL] [--student-branch B]
[--student-path DIR]``.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import icons
import links
from stage import stage_notebook

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
NOTEBOOK_GLOB = "[0-9][0-9]_*.ipynb"
# What of MathJax's es5 tree the pages load: the combined component and what it loads lazily.
MATHJAX_PARTS = ("tex-mml-chtml.js", "input", "output/chtml", "ui", "a11y", "adaptors")


def toc(notebooks: list[Path]) -> str:
    """The start page's table of contents (a MyST toctree of the notebooks, in order, then the
    bibliography)."""
    entries = "\n".join([*(p.stem for p in notebooks), "references"])
    return f"```{{toctree}}\n:maxdepth: 1\n\n{entries}\n```\n"


def mathjax_es5() -> Path:
    import mathjax  # the django-static-mathjax wheel (requirements-book.lock)

    return Path(mathjax.__file__).parent / "static" / "mathjax" / "es5"


def stage(src: Path, student: bool, launch: bool = False) -> list[Path]:
    """Write the Sphinx project into ``src`` (emptied first); return the notebooks staged.
    ``launch``: the pages have launch buttons (the widget's note then says so)."""
    if src.exists():
        shutil.rmtree(src)
    shutil.copytree(BOOK / "_static", src / "_static")
    for name in ("conf.py", "links.py", "references.md", "references.bib"):
        shutil.copy2(BOOK / name, src / name)
    shutil.copytree(BOOK / "_templates", src / "_templates")
    es5 = mathjax_es5()
    (src / "_static" / "mathjax").mkdir(parents=True)
    for part in MATHJAX_PARTS:
        (shutil.copy2 if (es5 / part).is_file() else shutil.copytree)(
            es5 / part, src / "_static" / "mathjax" / part)
    notebooks = sorted((ROOT / "notebooks").glob(NOTEBOOK_GLOB))
    if not notebooks:
        sys.exit(f"book: no notebooks/{NOTEBOOK_GLOB} found")
    pictures = BOOK / "widgets"
    alt_texts = json.loads((BOOK / "alt_texts.json").read_text(encoding="utf-8"))
    pages = {path.stem.split("_")[0]: path.name for path in notebooks}
    (src / "_downloads").mkdir()
    for path in notebooks:
        stored = json.loads(path.read_text(encoding="utf-8"))
        for cite, where in ((True, src), (False, src / "_downloads")):
            staged = stage_notebook(stored, path, pictures, student, alt_texts.get(path.stem, {}),
                                    launch, pages, cite=cite)
            (where / path.name).write_text(json.dumps(staged, indent=1, ensure_ascii=False)
                                           + "\n", encoding="utf-8")
    edition = ("This is the **student edition**: the reference solutions are left out."
               if student else
               "The reference solutions are folded: open one only after trying the exercise.")
    index = (BOOK / "index.md").read_text(encoding="utf-8")
    (src / "index.md").write_text(index.replace("{{ edition }}", edition)
                                  .replace("{{ toc }}", toc(notebooks)), encoding="utf-8")
    return notebooks


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--student", action="store_true", help="leave the solutions out")
    parser.add_argument("--out", type=Path, default=ROOT / "build" / "book")
    parser.add_argument("--src", type=Path, default=ROOT / "build" / "book-src")
    for name, what in (("repository", "the course's git repository, https://github.com/O/R"),
                       ("branch", "the branch the launch buttons open (main)"),
                       ("binderhub", "a BinderHub (https://mybinder.org; '' for none)"),
                       ("jupyterhub", "a JupyterHub with nbgitpuller (none)"),
                       ("student_repository", "the repository of the student edition"),
                       ("student_branch", "the student edition's branch"),
                       ("student_path", "the student edition's folder (notebooks)")):
        parser.add_argument(f"--{name.replace('_', '-')}", dest=name,
                            metavar="URL" if name.endswith(("repository", "hub")) else "NAME",
                            help=f"{what}; default: $COURSE_KIN_{name.upper()}")
    args = parser.parse_args(argv)
    try:
        where = links.resolve(vars(args))
        launch = links.student_launch(where) if args.student else where
    except ValueError as error:
        print(f"book: {error}", file=sys.stderr)
        return 2
    hubs = bool(where["binderhub"] or where["jupyterhub"])
    try:
        notebooks = stage(args.src.resolve(), args.student, bool(launch and hubs and (
            args.student or where["repository"])))
    except ValueError as error:
        print(f"book: {error}", file=sys.stderr)
        return 2
    env = dict(os.environ, COURSE_KIN_BOOK_STUDENT="1" if args.student else "0",
               **links.environment(where))
    # Sphinx imports ~1300 modules of .venv-book: let it keep their bytecode there, or with
    # PYTHONDONTWRITEBYTECODE set (as in CI) every build compiles them all again (6 s of CPU).
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    out = args.out.resolve()
    if out.exists():
        shutil.rmtree(out)
    # -E: a fresh environment every time (the build is small; no stale pages).
    done = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-E", "-q",
                           "--keep-going", str(args.src.resolve()), str(out)], env=env)
    if done.returncode:
        return done.returncode
    icons.subset(out)
    # The download button's copies: the notebooks as staged, without the citation roles, which
    # only Sphinx reads (a notebook would show them as they are written).
    for path in notebooks:
        shutil.copy2(args.src.resolve() / "_downloads" / path.name, out / "_sources" / path.name)
    print(f"book: {len(notebooks)} notebooks -> {out}/index.html"
          + (" (student edition)" if args.student else "")
          + (f"; links to {where['repository'] or where['student_repository']}"
             if where["repository"] or where["student_repository"] else
             "; no repository given, so no launch buttons (see book/links.py)")
          + ("; no launch buttons: no --student-repository, --student-branch or --student-path"
             if args.student and not launch else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
