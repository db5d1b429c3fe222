"""How long one update of the explorer takes: compute the poses and errors, redraw, render the PNG.

Issue 5 asks for at most 100 ms per update (a slider that lags feels broken). Each measured update
goes through the same path as a student's slider move: a slider's ``value`` is set, its observer
calls ``Explorer.update``, which evaluates the vectorised model (``numeric.pose_function``) for the
readout, every frame (``chain.chain_numeric``) for the drawing, moves the matplotlib artists in
place (``plotting``), renders the figure to PNG with Agg and writes the readout.

The parts are also timed alone: the computation only (model, frames, measures), and the rendering
only (``savefig`` to PNG). Sending the PNG to the browser is not included (it is a local websocket
message of some 40 kB).

Exit status 1 if the median update is over the budget. The best time is what an update costs on
an idle core; the median and the 95th percentile also show what else the machine is doing (run it
alone: on a 2-core machine shared with other jobs the median can double).

    python benchmarks/bench_widget.py            # 60 updates
    python benchmarks/bench_widget.py --n 200
"""

from __future__ import annotations

import argparse
import io
import os
import platform
import statistics
import sys
import time

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

from course_kin.model.chain import chain_numeric  # noqa: E402
from course_kin.numeric.pose_error import orientation_error, position_error  # noqa: E402
from course_kin.teaching.widgets import Explorer  # noqa: E402

BUDGET_S = 0.100


def _summary(name: str, times: list[float]) -> str:
    ms = sorted(t * 1e3 for t in times)
    p95 = ms[min(len(ms) - 1, int(round(0.95 * (len(ms) - 1))))]
    return (f"  {name:38s} best {ms[0]:6.1f} ms   median {statistics.median(ms):6.1f} ms   "
            f"p95 {p95:6.1f} ms   max {ms[-1]:6.1f} ms")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=60, help="number of measured updates")
    args = parser.parse_args(argv)
    if args.n < 5:
        parser.error("--n: expected at least 5")

    t0 = time.perf_counter()
    explorer = Explorer()
    first = time.perf_counter() - t0
    rng = np.random.default_rng(5)
    names = list(explorer.sliders)
    for _ in range(3):  # warm-up: caches, fonts
        explorer.update()

    updates = []
    for _ in range(args.n):
        name = names[rng.integers(len(names))]
        slider = explorer.sliders[name]
        steps = round((slider.max - slider.min) / slider.step)
        value = slider.min + slider.step * int(rng.integers(steps + 1))
        if value == slider.value:
            value = slider.min if value != slider.min else slider.max
        count = explorer.updates
        t = time.perf_counter()
        slider.value = value  # the observer runs the whole update
        updates.append(time.perf_counter() - t)
        assert explorer.updates == count + 1, "the slider did not trigger exactly one update"

    q, dq, dl, k = explorer._arrays()
    compute = []
    for _ in range(args.n):
        t = time.perf_counter()
        T = explorer._fk(np.stack([q, q]), dq=np.stack([np.zeros(5), dq]),
                         dl=np.stack([np.zeros(5), dl]))
        position_error(T[0], T[1])
        orientation_error(T[0], T[1])
        chain_numeric(explorer.scheme, q)
        chain_numeric(explorer.scheme, q, dq=k * dq, dl=k * dl)
        compute.append(time.perf_counter() - t)
    render = []
    for _ in range(args.n):
        t = time.perf_counter()
        explorer.figure.savefig(io.BytesIO(), format="png", dpi=explorer.dpi)
        render.append(time.perf_counter() - t)

    median = statistics.median(updates)
    print("course_kin explorer benchmark, " + time.strftime("%Y-%m-%d %H:%M"))
    print(f"python {platform.python_version()}, matplotlib {matplotlib.__version__}, "
          f"numpy {np.__version__}, {platform.machine()}")
    print(f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"first Explorer() (model compiled, figure made, first render): {first:.3f} s")
    print(f"{args.n} updates, each a slider change of a random slider:")
    print(_summary("whole update (compute + draw + PNG)", updates))
    print(_summary("compute only (model, frames, errors)", compute))
    print(_summary("render only (Agg savefig to PNG)", render))
    print(f"PNG size {len(explorer.image.value) / 1024:.0f} kB")
    verdict = "within" if median <= BUDGET_S else "OVER"
    print(f"median update {median * 1e3:.1f} ms: {verdict} the budget of {BUDGET_S * 1e3:.0f} ms")
    return 0 if median <= BUDGET_S else 1


if __name__ == "__main__":
    sys.exit(main())
