#!/usr/bin/env bash
# The explorer of notebook 09 in a real browser (make test-browser), and the course website.
#
# Starts JupyterLab from .venv on 127.0.0.1 (random free port, random token, throw-away config,
# runtime, data and settings directories, so nobody's own Jupyter settings interfere), opens
# notebooks/09_explorer.ipynb in headless Chromium through Playwright's Python package, runs all
# cells, checks that the widget rendered without error, moves sliders and checks that the readout
# follows (tests/browser/test_explorer_browser.py). The server and its kernels are stopped on exit,
# also on failure. The website of `make book` (COURSE_KIN_BOOK_DIR, default build/book, built here
# if missing) is served and crawled by tests/browser/test_book.py. Exits non-zero on any failure.
#
# Needs Debian's chromium package (installed here with apt-get if /usr/bin/chromium is missing;
# Playwright's own browser download is never used), npm (Debian's, installed the same way if
# missing) for axe-core, and the venv of `make install`.
# Usage: tests/browser/run.sh [pytest arguments, default tests/browser: every browser test]
# Environment: VENV (default .venv), CHROMIUM (default /usr/bin/chromium), COURSE_KIN_BOOK_DIR,
# the COURSE_KIN_REPOSITORY... variables the book was built with (test_book.py checks its links),
# COURSE_KIN_SCREENSHOT_DIR (default: a new temporary directory, printed at the end).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
VENV="${VENV:-$ROOT/.venv}"
PY="$VENV/bin/python"
export CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
START=$SECONDS

if [ ! -x "$PY" ]; then
    echo "test-browser: $PY not found; run 'make install' first" >&2
    exit 1
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
if [ ! -x "$CHROMIUM" ]; then
    echo "test-browser: $CHROMIUM not found, installing Debian's chromium package"
    $SUDO apt-get update -q
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends chromium
fi
"$PY" -c "import playwright.sync_api" || {
    echo "test-browser: Playwright's Python package is missing from $VENV (make install)" >&2
    exit 1
}

# axe-core, the accessibility audit of test_book.py, from the npm registry at the version pinned
# by tests/browser/package-lock.json, into build/axe/ (npm ci; again only when the lock changed).
AXE_DIR="$ROOT/build/axe"
export COURSE_KIN_AXE="$AXE_DIR/node_modules/axe-core/axe.min.js"
if [ ! -f "$COURSE_KIN_AXE" ] || ! cmp -s tests/browser/package-lock.json "$AXE_DIR/package-lock.json"; then
    if ! command -v npm >/dev/null; then
        echo "test-browser: npm not found, installing Debian's npm package"
        $SUDO apt-get update -q
        DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends npm
    fi
    rm -rf "$AXE_DIR"
    mkdir -p "$AXE_DIR"
    cp tests/browser/package.json tests/browser/package-lock.json "$AXE_DIR/"
    npm ci --prefix "$AXE_DIR" --ignore-scripts --no-audit --no-fund --loglevel=error
fi

# The course website for test_book.py: built by `make book` (make test-browser builds it first).
export COURSE_KIN_BOOK_DIR="${COURSE_KIN_BOOK_DIR:-$ROOT/build/book}"
if [ ! -f "$COURSE_KIN_BOOK_DIR/index.html" ]; then
    echo "test-browser: no $COURSE_KIN_BOOK_DIR/index.html, building the book"
    make -C "$ROOT" book BOOK_DIR="$COURSE_KIN_BOOK_DIR"
fi

WORK="$(mktemp -d -t course-kin-browser.XXXXXX)"
export COURSE_KIN_SCREENSHOT_DIR="${COURSE_KIN_SCREENSHOT_DIR:-$(mktemp -d -t course-kin-shots.XXXXXX)}"
SERVER_PID=""

stop_server() {
    # The server runs in its own process group (setsid): stop it and the kernels it started.
    if [ -n "$SERVER_PID" ] && kill -0 "$SERVER_PID" 2>/dev/null; then
        kill -TERM -- "-$SERVER_PID" 2>/dev/null || true
        for _ in $(seq 50); do
            kill -0 "$SERVER_PID" 2>/dev/null || break
            sleep 0.1
        done
        kill -KILL -- "-$SERVER_PID" 2>/dev/null || true
    fi
    SERVER_PID=""
}

cleanup() {
    local status=$?
    trap - EXIT INT TERM
    stop_server
    if [ "$status" -ne 0 ] && [ -f "$WORK/server.log" ]; then
        echo "--- end of the JupyterLab log ($WORK/server.log):" >&2
        tail -n 30 "$WORK/server.log" >&2 || true
    else
        rm -rf "$WORK"
    fi
    echo "test-browser: screenshots in $COURSE_KIN_SCREENSHOT_DIR"
    if [ "$status" -eq 0 ]; then
        echo "test-browser: passed in $((SECONDS - START)) s"
    else
        echo "test-browser: FAILED (exit $status) after $((SECONDS - START)) s" >&2
    fi
    exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# A throw-away Jupyter: config, runtime, data (kernelspecs), lab settings and workspaces.
export JUPYTER_CONFIG_DIR="$WORK/config"
export JUPYTER_RUNTIME_DIR="$WORK/runtime"
export JUPYTER_DATA_DIR="$WORK/data"
export JUPYTERLAB_SETTINGS_DIR="$WORK/lab-settings"
export JUPYTERLAB_WORKSPACES_DIR="$WORK/lab-workspaces"
export IPYTHONDIR="$WORK/ipython"
export JUPYTER_PLATFORM_DIRS=1
unset MPLBACKEND JUPYTER_PATH JUPYTER_CONFIG_PATH || true
mkdir -p "$JUPYTER_CONFIG_DIR" "$JUPYTER_RUNTIME_DIR" "$JUPYTER_DATA_DIR" "$JUPYTERLAB_WORKSPACES_DIR" \
    "$JUPYTERLAB_SETTINGS_DIR/@jupyterlab/apputils-extension" \
    "$JUPYTERLAB_SETTINGS_DIR/@jupyterlab/docmanager-extension"
# No news or update checks (no internet, and no pop-up over the notebook).
echo '{"fetchNews": "false", "checkForUpdates": false}' \
    > "$JUPYTERLAB_SETTINGS_DIR/@jupyterlab/apputils-extension/notification.jupyterlab-settings"
# Never autosave: the run must not write its outputs into notebooks/09_explorer.ipynb.
echo '{"autosave": false}' \
    > "$JUPYTERLAB_SETTINGS_DIR/@jupyterlab/docmanager-extension/plugin.jupyterlab-settings"

PORT="$("$PY" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
TOKEN="$("$PY" -c 'import secrets; print(secrets.token_hex(24))')"
export COURSE_KIN_LAB_URL="http://127.0.0.1:$PORT"
export COURSE_KIN_LAB_TOKEN="$TOKEN"

setsid "$VENV/bin/jupyter" lab --no-browser \
    --ServerApp.ip=127.0.0.1 --ServerApp.port="$PORT" --ServerApp.port_retries=0 \
    --IdentityProvider.token="$TOKEN" --ServerApp.root_dir="$ROOT/notebooks" \
    --ServerApp.allow_root=True --ServerApp.open_browser=False \
    >"$WORK/server.log" 2>&1 < /dev/null &
SERVER_PID=$!

# Wait (at most 60 s) until the server answers with the token.
"$PY" - "$SERVER_PID" <<'PYEOF'
import os, sys, time, urllib.request
pid, url = int(sys.argv[1]), os.environ["COURSE_KIN_LAB_URL"]
headers = {"Authorization": "token " + os.environ["COURSE_KIN_LAB_TOKEN"]}
deadline = time.monotonic() + 60
while True:
    try:
        os.kill(pid, 0)
    except OSError:
        sys.exit("test-browser: JupyterLab exited before answering")
    try:
        with urllib.request.urlopen(urllib.request.Request(url + "/api/status", headers=headers),
                                    timeout=2) as reply:
            if reply.status == 200:
                break
    except OSError:
        pass
    if time.monotonic() > deadline:
        sys.exit("test-browser: JupyterLab did not answer within 60 s")
    time.sleep(0.3)
PYEOF
echo "test-browser: JupyterLab answers on 127.0.0.1:$PORT after $((SECONDS - START)) s"

# Arguments, if any, replace the default selection of tests (e.g. run.sh tests/browser).
if [ "$#" -eq 0 ]; then set -- tests/browser; fi
"$PY" -m pytest -p no:cacheprovider -q -s "$@"
