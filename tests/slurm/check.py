"""``python check.py DIR``: the class graded on Slurm, checked. The shards joined by grade-merge
equal the one unsharded run byte for byte (grades and gradebook), every student is in exactly
one shard, and each student's notebook-00 statuses are the ones expected.json says (so a grader
that failed everywhere, "error" for all, cannot pass by being equally wrong twice)."""

import csv
import json
import sys
from pathlib import Path


def rows(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def main(out: Path) -> list[str]:
    problems = []
    for name in ("grades", "book"):
        merged, single = out / f"merged-{name}.csv", out / f"single-{name}.csv"
        if merged.read_bytes() != single.read_bytes():
            problems.append(f"{merged.name} differs from {single.name}")
    expected = json.loads((out / "expected.json").read_text(encoding="utf-8"))
    shards = [{r["student"] for r in rows(p)} for p in sorted(out.glob("grades-[0-9]*.csv"))]
    if len(shards) != 4 or any(not s for s in shards):
        problems.append(f"expected 4 non-empty shards, found {[len(s) for s in shards]}")
    seen = [s for shard in shards for s in shard]
    if sorted(seen) != sorted(expected):
        problems.append("the shards do not hold every student exactly once")
    got = {}
    for r in rows(out / "single-grades.csv"):
        if r["notebook"] == "00_start_here":
            got.setdefault(r["student"], {})[r["exercise"]] = r["status"]
    for student, want in expected.items():
        have = got.get(student, {})
        if want is None:
            if not have or "correct" in have.values():
                problems.append(f"{student}: expected nothing correct, got {have}")
        elif have != want:
            problems.append(f"{student}: expected {want}, got {have}")
    return problems


if __name__ == "__main__":
    found = main(Path(sys.argv[1]))
    for line in found:
        print("test-slurm: FAIL:", line)
    if not found:
        print("test-slurm: merged shards equal the unsharded run; all 12 students as expected")
    sys.exit(1 if found else 0)
