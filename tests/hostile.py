"""Hostile argument values for the API's property tests (issue 20, item 8): what a caller may pass by mistake.

``HOSTILE`` draws None, mappings, strings, bytes, bools, NaN, infinities, zero, negatives,
huge numbers, and tuples of the wrong length or with such items. ``PACKAGE_ERRORS`` are the
errors the package raises for bad input; anything else (TypeError, AttributeError,
IndexError, ZeroDivisionError, LinAlgError, a bare ValueError) is a defect.
"""

from __future__ import annotations

import math

from hypothesis import strategies as st

SCALARS = st.one_of(
    st.none(), st.booleans(), st.text(max_size=4), st.binary(max_size=3),
    st.sampled_from([math.nan, math.inf, -math.inf, 0, 0.0, -1, -1.0, 1e300, -1e300, 5e-324]),
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
)
HOSTILE = st.one_of(
    SCALARS,
    st.dictionaries(st.text(max_size=3), SCALARS, max_size=3),
    st.lists(SCALARS, max_size=4).map(tuple),
    st.lists(SCALARS, max_size=4),
    st.sets(st.integers(0, 5), max_size=3),
)


def package_errors():
    """The package's own error types for bad input (SpecError and its subclasses included)."""
    from flexswing.clubs.fitting import FittingError
    from flexswing.common.errors import SpecError
    from flexswing.common.files import LocatedFileError
    from flexswing.planning.planner import PlanningError
    from flexswing.sweeps.designs import SweepError

    return (SpecError, FittingError, PlanningError, SweepError, LocatedFileError)


def raises_only_package_errors(call) -> BaseException | None:
    """Run ``call()``; return the package error it raised (None if none); any other exception fails the test."""
    errors = package_errors()
    try:
        call()
    except errors as exc:
        return exc
    return None
