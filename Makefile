# course_kin: run the course (make lab) and check it (make test).
# Everything lives in .venv/ at the root of the repository, made with the system python3 from the
# pinned lock (requirements.lock: one version of each package, with its hashes, for every Python
# from 3.11.5 to 3.14), so every classroom runs the same versions, checked by pip's hash mode.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
NBVAL  := --nbval --nbval-current-env --nbval-sanitize-with nbval_sanitize.cfg
LAB_ARGS ?=
# Jupyter refuses to run as root unless told; root is what containers and CI machines are.
ROOT_ARG := $(if $(filter 0,$(shell id -u 2>/dev/null)),--allow-root)

.PHONY: install lab test lint unit doctest notebooks test-browser test-slurm bench student book \
	lock clean grading-tools

install: $(STAMP)

# pip byte-compiles what it installs, but not the editable package: compileall does, once, so
# that no process (every graded kernel, every CLI call; PYTHONDONTWRITEBYTECODE set or a
# read-only sandbox) compiles course_kin from source again. A .pyc whose source has changed
# since is not used: Python compiles that file anew.
$(STAMP): requirements.lock pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11, 5) else "the lock needs Python >= 3.11.5, found " + sys.version.split()[0])'
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes -r requirements.lock
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps -e .
	$(BIN)/python -m compileall -q src
	@touch $(STAMP)

# JupyterLab on loopback only, token authentication kept; it prints its URL (with the token).
lab: install
	$(BIN)/jupyter lab --ServerApp.ip=127.0.0.1 --ServerApp.root_dir=notebooks $(ROOT_ARG) $(LAB_ARGS)

test: lint unit doctest notebooks

lint: install
	$(BIN)/ruff check src tests benchmarks notebooks

# nbval is loaded only where notebooks are checked: its imports cost seconds in every pytest process
# and every xdist worker. --dist loadgroup: the tests that share one real grading run (a module
# fixture, marked xdist_group) stay on one worker, which makes the run once.
unit: install grading-tools
	$(BIN)/pytest -q -p no:cacheprovider -p no:nbval -n 2 --dist loadgroup tests --ignore=tests/browser

# The grader's sandbox: Debian's bubblewrap (bwrap), installed with apt-get if missing, as
# tests/browser/run.sh installs chromium. `course-kin grade` refuses to run without it.
grading-tools:
	@command -v bwrap >/dev/null 2>&1 || { \
		echo "grading-tools: bwrap not found, installing Debian's bubblewrap package"; \
		SUDO=$$( [ "$$(id -u)" -ne 0 ] && echo sudo ); \
		$$SUDO apt-get update -q && \
		DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -q --no-install-recommends bubblewrap; }
	@command -v prlimit >/dev/null 2>&1 && command -v setpriv >/dev/null 2>&1 || { \
		echo "grading-tools: prlimit and setpriv (util-linux) are needed" >&2; exit 1; }

# No doctest uses hypothesis: its pytest plugin would import all of it for its end-of-run summary.
doctest: install
	$(BIN)/pytest -q -p no:cacheprovider -p no:nbval -p no:hypothesispytest --doctest-modules src

# Strict nbval: every stored output is compared (only sanitized timings may differ).
# tests/nbval_lean.py (first, so before nbval imports nbformat) spares each of the three
# processes jsonschema's IRI grammar, 1.8 s of CPU, and starts each notebook's kernel as the
# grader does, without debugpy (0.15 s a kernel); `python -m` puts the root on the path for it.
# Nor does it need hypothesis, whose plugin imports it all for its summary (0.6 s of CPU).
notebooks: install
	$(BIN)/python -m pytest -q -p no:cacheprovider -p no:hypothesispytest -p tests.nbval_lean $(NBVAL) -n 2 --dist loadfile notebooks

# The browser tests: the notebooks in JupyterLab, and the course website (built first). The site
# is built with its launch buttons and repository links pointing to example addresses, unless
# COURSE_KIN_REPOSITORY and COURSE_KIN_JUPYTERHUB say otherwise: test_book.py checks the links
# against the same variables (links only; nothing is fetched from them).
test-browser: export COURSE_KIN_REPOSITORY ?= https://github.com/example/course_kin
test-browser: export COURSE_KIN_JUPYTERHUB ?= https://hub.example.org
test-browser: install book
	$(BOOK_VENV)/bin/python -m doctest book/stage.py book/links.py book/icons.py
	COURSE_KIN_BOOK_DIR=$(BOOK_DIR) bash tests/browser/run.sh

# A real engine: a one-node Slurm cluster started here (Debian's slurm-wlm and munge, installed
# with apt-get if missing; as root) in a temporary folder, a class of 12 graded as an array job of
# 4 shards (tests/slurm/grade.sh, the guide's recipe), joined with grade-merge and compared byte
# for byte with one unsharded run; the daemons stopped and the folder removed at the end.
test-slurm: install grading-tools
	COURSE_KIN_BIN=$(abspath $(BIN)) bash tests/slurm/run.sh

# Speed, as ratios measured in one run (minutes: the paper's way alone takes over a minute).
bench: install
	for b in benchmarks/bench_*.py; do nice $(BIN)/python "$$b" || exit 1; done

# The student edition: the notebooks without the reference solutions (cells tagged `solution`)
# and without stored outputs, in $(STUDENT_DIR)/. The exercises' checks then say "Not yet".
# The cells keep their exercise ids (metadata `course_kin`), which grading uses. It never writes
# into an existing folder (a student's work may be there) unless FORCE=1.
# nbconvert is run without jsonschema's IRI grammar (rfc3987_syntax builds its parsers at import:
# 1.6 s of CPU, half of the edition's; no notebook schema uses it), as the grader reads notebooks.
STUDENT_DIR ?= student
FORCE ?=
NBCONVERT := $(BIN)/python -c 'import sys; sys.modules["rfc3987_syntax"] = None; \
	from nbconvert.nbconvertapp import main; sys.exit(main())'
student: install
	$(if $(and $(wildcard $(STUDENT_DIR)),$(if $(filter 1,$(FORCE)),,refuse)),$(error $(STUDENT_DIR)/ exists and may hold a student's work; choose another STUDENT_DIR=... or add FORCE=1 to overwrite it))
	$(NBCONVERT) --log-level=WARN --to notebook --output-dir $(STUDENT_DIR) \
		--TagRemovePreprocessor.enabled=True \
		--TagRemovePreprocessor.remove_cell_tags=solution \
		--ClearOutputPreprocessor.enabled=True \
		--ClearMetadataPreprocessor.enabled=True --ClearMetadataPreprocessor.preserve_nb_metadata_mask=kernelspec \
		--ClearMetadataPreprocessor.preserve_cell_metadata_mask=course_kin \
		notebooks/[0-9][0-9]_*.ipynb
	@echo "student edition in $(STUDENT_DIR)/"

# The course as a static website in $(BOOK_DIR)/, from the stored notebooks (nothing is run);
# `make book STUDENT=1` leaves the reference solutions out (in build/book-student/). Its tools
# (Sphinx, myst-nb; pyproject's `book` extra) are pinned in requirements-book.lock, constrained to
# requirements.lock, and live in their own venv, $(BOOK_VENV)/ (installed with uv: seconds, not
# minutes), so `make install` and what a student installs to run the course do not change.
STUDENT ?=
BOOK_DIR ?= build/book$(if $(filter 1 yes true,$(STUDENT)),-student)
BOOK_VENV := .venv-book
BOOK_STAMP := $(BOOK_VENV)/.installed
UV_VERSION := 0.13.15
book: $(BOOK_STAMP)
	$(BOOK_VENV)/bin/python book/build.py --out $(BOOK_DIR) $(if $(filter 1 yes true,$(STUDENT)),--student)

$(BOOK_STAMP): requirements-book.lock
	$(PYTHON) -m venv $(BOOK_VENV)
	$(BOOK_VENV)/bin/python -m pip install --quiet --disable-pip-version-check uv==$(UV_VERSION)
	$(BOOK_VENV)/bin/python -m uv pip install --quiet --python $(BOOK_VENV)/bin/python \
		--require-hashes -r requirements-book.lock
	@touch $@

# Refresh the pinned locks from pyproject.toml (universal: Linux, macOS, Windows), with hashes.
# --fork-strategy fewest: one version of each package for every Python from 3.11.5 on (where
# a package has one that installs on all of them), not the newest for each Python.
LOCK_ARGS := --universal --python-version 3.11.5 --fork-strategy fewest --generate-hashes
lock:
	$(PYTHON) -m pip install --quiet uv==$(UV_VERSION)
	$(PYTHON) -m uv pip compile pyproject.toml --extra test $(LOCK_ARGS) --upgrade -o requirements.lock
	$(PYTHON) -m uv pip compile pyproject.toml --extra book $(LOCK_ARGS) -c requirements.lock \
		--upgrade -o requirements-book.lock

clean:
	rm -rf $(VENV) $(BOOK_VENV) build .pytest_cache .ruff_cache .hypothesis src/*.egg-info
