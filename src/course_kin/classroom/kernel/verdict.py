"""The one line a check prints: ``Correct: ...``, ``Not yet: ...`` (with a hint) or
``Undecided: ...`` (the check ran out of time; the answer may be right).

The grader reads the same line back (:func:`status_of`), so a grade is the verdict the student's
own check gives.

>>> report(False, "x", "got 2", "add one")
Not yet: x: got 2. Hint: add one
False
>>> status_of("Not yet: x: got 2. Hint: add one")
'not yet'
"""

from __future__ import annotations

#: The first words of a verdict line -> the status a grade gives it.
VERDICTS = {"Correct": "correct", "Not yet": "not yet", "Undecided": "undecided"}


def line(verdict: str, what: str, detail: str = "", hint: str = "") -> str:
    """``<verdict>: <what>[: <detail>][. Hint: <hint>]``."""
    return (f"{verdict}: {what}" + (f": {detail}" if detail else "")
            + (f". Hint: {hint}" if hint else ""))


def report(ok: bool, what: str, detail: str = "", hint: str = "") -> bool:
    """Print the line of a verdict, ``Correct: ...`` or ``Not yet: ...``; return ``ok``."""
    print(line("Correct", what) if ok else line("Not yet", what, detail, hint))
    return ok


def undecided(what: str, timeout, context: str = "", hint: str = "") -> bool:
    """Print the line of a check that could not decide in time, ``Undecided: ...``; return
    False. Not a "Not yet": the answer may be right, the check could not tell in time."""
    print(line("Undecided", what, f"{timeout}" + (f" ({context})" if context else ""), hint))
    return False


def status_of(text: str) -> str | None:
    """The status ("correct", "not yet", "undecided") of the last verdict line in ``text``,
    or None when it holds none."""
    for row in reversed(text.splitlines()):
        for words, status in VERDICTS.items():
            if row.startswith(words + ": "):
                return status
    return None
