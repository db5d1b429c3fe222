"""Where the website's launch buttons and repository links point, chosen when it is built.

Each is an option of ``book/build.py`` or, when the option is not given, an environment variable
(``make book`` passes the environment through: ``COURSE_KIN_JUPYTERHUB=https://hub.example.edu
make book``):

``--repository`` / ``COURSE_KIN_REPOSITORY``
    the course's public git repository, ``https://github.com/OWNER/REPO`` (or ``gitlab.com``).
    Unset, it is the repository being built when the build runs in GitHub Actions
    (``GITHUB_SERVER_URL``/``GITHUB_REPOSITORY``, as for the Pages site), and otherwise none:
    then the site has no launch button and no repository or issue link, rather than links to a
    guessed address. ``""`` switches them off.
``--branch`` / ``COURSE_KIN_BRANCH``
    the branch the launch buttons open (default ``main``).
``--binderhub`` / ``COURSE_KIN_BINDERHUB``
    a BinderHub (default ``https://mybinder.org``), which builds the course's environment from
    ``environment.yml``; ``""`` for no Binder button.
``--jupyterhub`` / ``COURSE_KIN_JUPYTERHUB``
    a JupyterHub with nbgitpuller (a university's, say): the button pulls the repository into the
    student's home there and opens the notebook. Default none.

The student edition (``--student``) must not launch the repository's own notebooks: they hold
the reference solutions and their stored "Correct" outputs. Its launch buttons open the student
edition where it is published, which its own three settings say:

``--student-repository`` / ``COURSE_KIN_STUDENT_REPOSITORY``
    the repository that holds it (default: the course's repository, on another branch or path);
``--student-branch`` / ``COURSE_KIN_STUDENT_BRANCH``
    its branch (default: the course's branch);
``--student-path`` / ``COURSE_KIN_STUDENT_PATH``
    its folder in that repository (default ``notebooks``; ``make student`` writes ``student/``).

With none of the three set, the student edition has no launch button at all (its repository and
issue links stay). Set, they must name something else than the full edition's notebooks (the
same repository, branch and ``notebooks`` folder is refused). The "Suggest edit" link (to the
page's notebook on the repository) is in the full edition only.

Colab is not offered: its machines do not have the course's package, which every notebook
imports.
"""

import os
import re

DEFAULTS = {"branch": "main", "binderhub": "https://mybinder.org", "jupyterhub": ""}
NAMES = ("repository", "branch", "binderhub", "jupyterhub",
         "student_repository", "student_branch", "student_path")
NOTEBOOKS = "notebooks"  # where the course's notebooks are in its repository
_REPOSITORY = re.compile(r"https://(github\.com|gitlab\.com)/[\w.-]+/[\w.-]+")
_HUB = re.compile(r"https?://[\w.-]+(:\d+)?(/[\w./~-]*)?")
_BRANCH = re.compile(r"[\w./-]+")
_PATH = re.compile(r"[\w.-]+(/[\w.-]+)*")


def _default(name: str, environ: dict) -> str:
    variable = f"COURSE_KIN_{name.upper()}"
    if variable in environ:
        return environ[variable]
    if name == "repository" and environ.get("GITHUB_REPOSITORY"):
        server = environ.get("GITHUB_SERVER_URL", "https://github.com")
        return f"{server}/{environ['GITHUB_REPOSITORY']}"
    return DEFAULTS.get(name, "")


def resolve(given: dict, environ: dict | None = None) -> dict:
    """The links' settings: ``given`` (None where an option was not given) over the environment
    and the defaults, checked; raises ValueError with a one-line message on a bad one.

    >>> resolve({"repository": "https://github.com/me/course_kin/"}, {})["repository"]
    'https://github.com/me/course_kin'
    >>> resolve({}, {"GITHUB_REPOSITORY": "org/kin"})["repository"]
    'https://github.com/org/kin'
    >>> resolve({"jupyterhub": "hub.example.edu"}, {})
    Traceback (most recent call last):
    ValueError: --jupyterhub must be an http(s) address, got 'hub.example.edu'
    """
    environ = os.environ if environ is None else environ
    values = {name: given.get(name) if given.get(name) is not None else _default(name, environ)
              for name in NAMES}
    values = {name: value.strip().rstrip("/") for name, value in values.items()}
    values["student_path"] = values["student_path"].strip("/")
    for name in ("repository", "student_repository"):
        values[name] = values[name].removesuffix(".git")
    repository = (_REPOSITORY, "https://github.com/OWNER/REPO or https://gitlab.com/OWNER/REPO")
    checks = {"repository": repository, "student_repository": repository,
              "branch": (_BRANCH, "a branch name"), "student_branch": (_BRANCH, "a branch name"),
              "student_path": (_PATH, "a folder of the repository (a/b)"),
              "binderhub": (_HUB, "an http(s) address"),
              "jupyterhub": (_HUB, "an http(s) address")}
    for name, (pattern, what) in checks.items():
        if values[name] and not pattern.fullmatch(values[name]):
            raise ValueError(f"--{name.replace('_', '-')} must be {what}, got {values[name]!r}")
    if not values["branch"]:
        values["branch"] = DEFAULTS["branch"]
    return values


def student_launch(values: dict) -> dict | None:
    """Where the student edition's launch buttons open it: its repository, branch and folder,
    or None (no launch button) when none of its settings is given; ValueError when they name
    the full edition's notebooks or no repository.

    >>> full = resolve({"repository": "https://github.com/me/kin"}, {})
    >>> student_launch(full) is None
    True
    >>> student_launch(dict(full, student_branch="student"))
    {'repository': 'https://github.com/me/kin', 'branch': 'student', 'path': 'notebooks'}
    >>> student_launch(dict(full, student_path="student"))["path"]
    'student'
    >>> student_launch(dict(full, student_branch="main"))
    Traceback (most recent call last):
    ValueError: the student edition's launch settings name the full edition (https://github.com/me/kin, branch main, notebooks/), whose notebooks hold the solutions
    """
    if not any(values.get(f"student_{name}") for name in ("repository", "branch", "path")):
        return None
    where = {"repository": values["student_repository"] or values["repository"],
             "branch": values["student_branch"] or values["branch"],
             "path": values["student_path"] or NOTEBOOKS}
    if not where["repository"]:
        raise ValueError("--student-branch and --student-path need a repository "
                         "(--student-repository or --repository)")
    if (where["repository"], where["branch"], where["path"]) == \
            (values["repository"], values["branch"], NOTEBOOKS):
        raise ValueError(f"the student edition's launch settings name the full edition "
                         f"({where['repository']}, branch {where['branch']}, {NOTEBOOKS}/), "
                         f"whose notebooks hold the solutions")
    return where


def environment(values: dict) -> dict:
    """The variables that hand the settings to ``conf.py`` (in the Sphinx process)."""
    return {f"COURSE_KIN_{name.upper()}": value for name, value in values.items()}


def theme_options(environ: dict, student: bool) -> dict:
    """sphinx-book-theme's options for the settings ``environment`` handed over (none: {}).

    The theme builds its launch URLs from ``repository_url``, ``repository_branch`` and
    ``path_to_docs``: in the student edition those name the student edition (and then the
    repository and issue links go to its repository too), or there are no launch buttons.

    >>> env = environment(resolve({"repository": "https://github.com/me/kin"}, {}))
    >>> sorted(theme_options(env, student=False)["launch_buttons"])
    ['binderhub_url', 'jupyterhub_url', 'notebook_interface']
    >>> "launch_buttons" in theme_options(env, student=True)
    False
    >>> theme_options(dict(env, COURSE_KIN_STUDENT_PATH="student"), True)["path_to_docs"]
    'student'
    """
    values = {name: environ.get(f"COURSE_KIN_{name.upper()}", "") for name in NAMES}
    if not values["repository"] and not values["student_repository"]:
        return {}
    values["branch"] = values["branch"] or DEFAULTS["branch"]
    launch = student_launch(values) if student else \
        {"repository": values["repository"], "branch": values["branch"], "path": NOTEBOOKS}
    shown = launch or {"repository": values["repository"] or values["student_repository"],
                       "branch": values["branch"], "path": NOTEBOOKS}
    options = {
        "repository_url": shown["repository"],
        "repository_branch": shown["branch"],
        "path_to_docs": shown["path"],  # the staged pages are PATH/NN_*.ipynb of the repository
        "use_repository_button": True,
        "use_issues_button": True,
        "use_edit_page_button": not student,
    }
    if launch:
        options["launch_buttons"] = {"notebook_interface": "jupyterlab",
                                     "binderhub_url": values["binderhub"],
                                     "jupyterhub_url": values["jupyterhub"]}
    return options
