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

Colab is not offered: its machines do not have the course's package, which every notebook
imports.
"""

import os
import re

DEFAULTS = {"branch": "main", "binderhub": "https://mybinder.org", "jupyterhub": ""}
_REPOSITORY = re.compile(r"https://(github\.com|gitlab\.com)/[\w.-]+/[\w.-]+")
_HUB = re.compile(r"https?://[\w.-]+(:\d+)?(/[\w./~-]*)?")
_BRANCH = re.compile(r"[\w./-]+")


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
              for name in ("repository", "branch", "binderhub", "jupyterhub")}
    values = {name: value.strip().rstrip("/") for name, value in values.items()}
    values["repository"] = values["repository"].removesuffix(".git")
    checks = {"repository": (_REPOSITORY, "https://github.com/OWNER/REPO or "
                                          "https://gitlab.com/OWNER/REPO"),
              "branch": (_BRANCH, "a branch name"),
              "binderhub": (_HUB, "an http(s) address"),
              "jupyterhub": (_HUB, "an http(s) address")}
    for name, (pattern, what) in checks.items():
        if values[name] and not pattern.fullmatch(values[name]):
            raise ValueError(f"--{name} must be {what}, got {values[name]!r}")
    if not values["branch"]:
        values["branch"] = DEFAULTS["branch"]
    return values


def environment(values: dict) -> dict:
    """The variables that hand the settings to ``conf.py`` (in the Sphinx process)."""
    return {f"COURSE_KIN_{name.upper()}": value for name, value in values.items()}


def theme_options(environ: dict) -> dict:
    """sphinx-book-theme's options for the settings ``environment`` handed over (none: {})."""
    repository = environ.get("COURSE_KIN_REPOSITORY", "")
    if not repository:
        return {}
    return {
        "repository_url": repository,
        "repository_branch": environ.get("COURSE_KIN_BRANCH") or DEFAULTS["branch"],
        "path_to_docs": "notebooks",  # the staged pages are notebooks/NN_*.ipynb of the repository
        "use_repository_button": True,
        "use_issues_button": True,
        "launch_buttons": {"notebook_interface": "jupyterlab",
                           "binderhub_url": environ.get("COURSE_KIN_BINDERHUB", ""),
                           "jupyterhub_url": environ.get("COURSE_KIN_JUPYTERHUB", "")},
    }
