"""flexswing.study.paper: the numbers of Suzuki & Inooka, each once; what the package defines is imported, not repeated."""

from __future__ import annotations

import math

import flexswing as fs
from flexswing.planning import planner
from flexswing.study import paper


def test_the_papers_numbers():
    assert paper.PAPER_TMAX_NM == 100.0 and paper.PAPER_BASE_TU_S == 0.116
    assert paper.PAPER_BASE_RELEASE_S == 0.140 and paper.PAPER_RELEASE_OFFSET_S == 0.020
    assert paper.PAPER_RIGID_TMAX_NM == 150.0 and paper.PAPER_E_HV_BAND_PERCENT == 3.0
    lo, hi = paper.PAPER_SPEED_RANGE_MPS
    assert (lo, hi) == (33.0, 42.0)


def test_what_the_package_defines_is_the_packages():
    """The plateau is TrapezoidTorque's default, the posture angle 3 pi/2 and its tolerance the planner's."""
    assert paper.PAPER_TE_S == fs.TrapezoidTorque().te_s == 0.05
    assert paper.POSTURE_ANGLE_RAD is planner.POSTURE_ANGLE_RAD
    assert math.isclose(paper.POSTURE_ANGLE_RAD, 1.5 * math.pi, rel_tol=1e-15)
    assert paper.PAPER_THETA_TOLERANCE_RAD is planner.PAPER_THETA_TOLERANCE_RAD
    assert set(paper.__all__) == {n for n in dir(paper) if n.startswith(("PAPER_", "POSTURE_"))}
