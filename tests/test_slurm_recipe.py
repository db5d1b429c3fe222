"""The guide's Slurm recipe is the script `make test-slurm` runs on a real one-node cluster."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SLURM = ROOT / "tests" / "slurm"


def _guide_block(marker: str) -> str:
    guide = (ROOT / "docs" / "INSTRUCTORS.md").read_text(encoding="utf-8")
    after = guide.split(f"<!-- {marker} -->", 1)[1]
    block = re.search(r"```[a-z]*\n(.*?)\n *```", after, re.S).group(1)
    return "\n".join(line.removeprefix("  ") for line in block.splitlines()) + "\n"


def test_the_guide_shows_grade_sh_as_it_is():
    assert _guide_block("slurm-recipe") == (SLURM / "grade.sh").read_text(encoding="utf-8")


def test_the_guide_submits_and_merges_as_the_test_does():
    guide = (ROOT / "docs" / "INSTRUCTORS.md").read_text(encoding="utf-8")
    run = (SLURM / "run.sh").read_text(encoding="utf-8")
    submit = "sbatch --wait --array=0-3 -o grade-%a.log grade.sh"
    assert submit in guide and "sbatch --wait --array=0-3 -o grade-%a.log grade.sh\n" in run
    assert "course-kin grade-merge grades-*.csv --out" in guide
    assert '"$BIN/course-kin" grade-merge grades-*.csv --out' in run


def test_the_cluster_is_configured_as_the_design_says_and_cleaned_up():
    run = (SLURM / "run.sh").read_text(encoding="utf-8")
    for line in ("SlurmUser=root", "AuthType=auth/munge", "ProctrackType=proctrack/linuxproc",
                 "TaskPlugin=task/none", "SelectType=select/cons_tres",
                 "NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$(nproc)"):
        assert line in run
    assert "trap cleanup EXIT" in run and 'rm -rf "$W"' in run
    assert "runuser -u munge -- munged" in run
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    assert "test-slurm:" in makefile and "tests/slurm/run.sh" in makefile
    assert "make test-slurm" in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
