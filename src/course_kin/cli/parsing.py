"""argparse for ``course-kin``, made strict: one-line errors, each option once, numbers as values.

- a usage error is one line in the style "what: expected X, got Y", raised as :class:`UsageError`
  (no usage block, no exit from inside argparse);
- an option given twice is refused (``Once``), never "the last one wins";
- negative numbers in every spelling ``float`` reads, ``-inf`` and ``-nan`` included, are values,
  so that :func:`finite_float` can refuse the non-finite ones by name.

>>> finite_float("-1e-3")
-0.001
>>> bool(NEGATIVE_NUMBER.match("-inf")), bool(NEGATIVE_NUMBER.match("--q"))
(True, False)
"""

from __future__ import annotations

import argparse
import math
import re


class UsageError(Exception):
    """A user mistake: reported as one line, exit status 2."""


#: Negative numbers, in every spelling ``float`` reads (``-1``, ``-.5``, ``-1e-3``, ``-1_000``,
#: ``-inf``, ``-NaN``), are values, not options: argparse's own test knows only ``-1`` and
#: ``-.5``, so ``--q -inf 0 0 0 0`` would say "expected 5 arguments" instead of "finite".
NEGATIVE_NUMBER = re.compile(
    r"^-((\d[\d_]*\.?[\d_]*|\.\d[\d_]*)(e[-+]?\d[\d_]*)?|inf|infinity|nan)$", re.IGNORECASE
)

#: argparse's messages, restyled as "what: expected X, got Y".
_RESTYLE = (
    (re.compile(r"^argument (\S+): invalid choice: (.*?) \(choose from (.*)\)$"),
     lambda m: f"{m[1]}: expected one of {m[3].replace(chr(39), '')}, got {m[2]}"),
    (re.compile(r"^argument (\S+): expected (\d+) arguments$"),
     lambda m: f"{m[1]}: expected {m[2]} values, got fewer"),
    (re.compile(r"^argument (\S+): expected at least one argument$"),
     lambda m: f"{m[1]}: expected at least one value, got none"),
    (re.compile(r"^argument (\S+): expected one argument$"),
     lambda m: f"{m[1]}: expected one value, got none"),
    (re.compile(r"^the following arguments are required: (.*)$"),
     lambda m: f"{m[1]}: expected a value (required), got none"),
    (re.compile(r"^unrecognized arguments: (.*)$"),
     lambda m: f"command line: expected only known options and their values (see --help), "
               f"got {m[1]!r}"),
    (re.compile(r"^argument (\S+): (.*)$"), lambda m: f"{m[1]}: {m[2]}"),
)


class Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (no usage block) raised as :class:`UsageError`,
    in the style "what: expected X, got Y"; negative numbers (:data:`NEGATIVE_NUMBER`) are values.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBER

    def error(self, message):
        for pattern, restyle in _RESTYLE:
            match = pattern.match(message)
            if match:
                message = restyle(match)
                break
        raise UsageError(message)


class Once(argparse.Action):
    """Store the option's value(s); an option given twice is refused (not "last one wins")."""

    def __call__(self, parser, namespace, values, option_string=None):
        given = namespace.__dict__.setdefault("_given", set())
        if self.dest in given:
            raise argparse.ArgumentError(self, "given twice")
        given.add(self.dest)
        setattr(namespace, self.dest, values)


class OnceFlag(Once):
    """A ``store_true`` flag that is refused when given twice."""

    def __init__(self, option_strings, dest, default=False, required=False, help=None):  # noqa: A002
        super().__init__(option_strings, dest, nargs=0, default=default, required=required,
                         help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        super().__call__(parser, namespace, True, option_string)


#: No angle (deg) or length (mm) on the command line is meaningful beyond this; larger values
#: would only overflow or lose every digit in the trigonometric functions.
MAX_MAGNITUDE = 1e9

def finite_float(text: str) -> float:
    """An argparse type: a finite real number of plausible size (at most 1e9 in magnitude).

    >>> finite_float("-1e-3")
    -0.001
    >>> finite_float("-inf")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected a finite number, got '-inf'
    """
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    if abs(value) > MAX_MAGNITUDE:
        raise argparse.ArgumentTypeError(
            f"expected a number between -{MAX_MAGNITUDE:g} and {MAX_MAGNITUDE:g}, got {text!r}"
        )
    return value


def integer_in(minimum: int, maximum: int | None, words: str):
    """An argparse type: an integer in ``[minimum, maximum]``, described as ``words``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or value < minimum or (maximum is not None and value > maximum):
            raise argparse.ArgumentTypeError(f"expected {words}, got {text!r}")
        return value

    return parse


non_negative_int = integer_in(0, None, "a non-negative integer")


def one_of(*choices: str):
    """An argparse type: one of ``choices``."""

    def parse(text: str) -> str:
        if text not in choices:
            raise argparse.ArgumentTypeError(f"expected one of {', '.join(choices)}, got {text!r}")
        return text

    return parse
