"""A class of 12 submissions of notebook 00, made the way tests/grading_helpers.py makes them, and
what each must get: ``python make_class.py DIR`` writes DIR/class/<student>/, DIR/names.txt and
DIR/expected.json (student -> {exercise: status}). The expected statuses follow from how each
submission was made (an answer replaced by a wrong one, the solutions removed, a file that is not
a notebook, no notebook at all), not from a grading run."""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from grading_helpers import IDS00, nb00, set_source, solutions, without_solutions, write  # noqa: E402

# (kind, how the notebook is changed, the statuses of 00-deg, 00-frame-of-T03, 00-delta-sign)
WRONG = {0: "answer_1 = sp.Integer(-15)\nanswer_1",   # degrees left unconverted
         1: "answer_2 = 3",                            # the other frame
         2: "answer_3 = 3.0"}                          # real minus nominal
KINDS = {
    "full": ("correct",) * 3,
    "wrong0": ("not yet", "correct", "correct"),
    "wrong1": ("correct", "not yet", "correct"),
    "wrong2": ("correct", "correct", "not yet"),
    "blank": None,                     # the student's edition, untouched: nothing correct
    "broken": ("error",) * 3,          # not a notebook
    "absent": ("not attempted",) * 3,  # no notebook 00 in the folder
}
CLASS = ["full", "wrong0", "full", "wrong1", "blank", "wrong2", "broken", "full", "wrong0",
         "absent", "wrong2", "wrong1"]


def submission(kind: str):
    nb = nb00()
    if kind.startswith("wrong"):
        i = int(kind[-1])
        set_source(solutions(nb)[i], WRONG[i])
    elif kind == "blank":
        without_solutions(nb)
    elif kind == "broken":
        return b"{this is not a notebook"
    return nb


def main(out: Path) -> None:
    expected, names = {}, []
    for n, kind in enumerate(CLASS):
        student = f"student{n:02d}-{kind}"
        names.append(student)
        folder = out / "class" / student
        if kind == "absent":
            folder.mkdir(parents=True)
            (folder / "notes.txt").write_text("nothing handed in\n", encoding="utf-8")
        else:
            write(folder, submission(kind))
        statuses = KINDS[kind]
        expected[student] = None if statuses is None else dict(zip(IDS00, statuses, strict=True))
    (out / "names.txt").write_text("\n".join(names) + "\n", encoding="utf-8")
    (out / "expected.json").write_text(json.dumps(expected, indent=1), encoding="utf-8")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
