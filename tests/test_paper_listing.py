"""The paper's printed symbolic results, mended, equal the package's derived model."""

import numpy as np
import pytest
import sympy

from course_kin.model.perturbation import derive
from course_kin.model.symbols import symbol
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
from course_kin.teaching import paper_listing as listing


@pytest.mark.parametrize("name", listing.NAMES)
def test_printed_equals_derived_with_errors(name):
    diff = (listing.parse(name) - listing.counterpart(name, derive(SCHEME, errors=True)))
    assert sympy.simplify(diff).is_zero_matrix


@pytest.mark.parametrize("name", listing.NAMES)
def test_printed_without_errors_equals_nominal(name):
    nominal = listing.parse(name, errors=False)
    assert not any(s.name.startswith("d") for s in nominal.free_symbols)
    diff = nominal - listing.counterpart(name, derive(SCHEME, errors=False))
    assert sympy.simplify(diff).is_zero_matrix


def test_numeric_equality_at_random_points():
    rng = np.random.default_rng(3)
    frames = derive(SCHEME, errors=True)
    names = SCHEME.q + SCHEME.l + SCHEME.dq + SCHEME.dl
    for name in ("T20", "R50", "p6"):
        printed = listing.parse(name)
        model = listing.counterpart(name, frames)
        for _ in range(5):
            point = dict(zip(names, rng.uniform(-2, 2, len(names)), strict=True))
            a = np.array(printed.xreplace(point).evalf(), dtype=float)
            b = np.array(model.xreplace(point).evalf(), dtype=float)
            np.testing.assert_allclose(a, b, atol=1e-12)


def test_symbols_are_the_package_symbols():
    free = set().union(*(listing.parse(n).free_symbols for n in listing.NAMES))
    assert free == set(SCHEME.q + SCHEME.l + SCHEME.dq + SCHEME.dl)
    assert all(s == symbol(s.name) for s in free)


def test_shapes():
    assert listing.parse("T20").shape == (4, 4)
    assert listing.parse("R40").shape == (3, 3)
    assert listing.parse("p6").shape == (3, 1)


def test_slips_are_found_and_mended():
    assert listing.slips("R30") == []
    assert ("11", "l1") in listing.slips("T20")
    assert ("sin(", "s(") in listing.slips("R60")
    for name in listing.NAMES:
        text = " ".join(e for row in listing.corrected(name) for e in row)
        assert "\n" not in text and "sin(" not in text
        assert not any(t in text.split("+") for t in ("10", "11", "12", "13", "14"))
        for pair in listing.slips(name):
            assert pair in listing.KNOWN_SLIPS


def test_correct_text_rules():
    assert listing.correct_text("d10 + 10") == "dl0 + l0"
    assert listing.correct_text("x*\n*y + 1.12 + 21") == "x*y + 1.12 + 21"


def test_bad_input():
    with pytest.raises(ValueError, match="name: expected one of"):
        listing.parse("T70")
    with pytest.raises(TypeError, match="text: expected a str"):
        listing.parse_entry(3)
    with pytest.raises(ValueError, match="frames: expected at least 6"):
        listing.counterpart("p6", derive(SCHEME)[:3])
