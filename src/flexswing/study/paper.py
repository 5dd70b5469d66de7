"""The numbers of Suzuki & Inooka that the reproduction compares with or starts from, in one place.

Figures, claims and plots take the paper's values from here; what the package itself
defines is imported, not repeated: the posture angle and the paper's theta_im tolerance
belong to the planner, the plateau Te to :class:`flexswing.TrapezoidTorque`.
"""

from __future__ import annotations

import dataclasses

from flexswing.planning.planner import PAPER_THETA_TOLERANCE_RAD, POSTURE_ANGLE_RAD
from flexswing.core.torque import TrapezoidTorque

PAPER_TE_S: float = next(f.default for f in dataclasses.fields(TrapezoidTorque) if f.name == "te_s")  # 50 ms plateau
PAPER_TMAX_NM = 100.0                 # the base case's Tmax (Figs. 4, 5, 9, 10)
PAPER_BASE_TU_S = 0.116               # the base case's Tu
PAPER_BASE_RELEASE_S = 0.140          # the base case's release reference time
PAPER_RELEASE_OFFSET_S = 0.020        # Fig. 4: releases this much earlier and later
PAPER_RIGID_TMAX_NM = 150.0           # Fig. 5: the rigid shaft's matching torque
PAPER_SPEED_RANGE_MPS = (33.0, 42.0)  # the head speeds the paper plans for
PAPER_E_HV_BAND_PERCENT = 3.0         # Fig. 11: the planner's e_hv band, +-3 %

__all__ = ["POSTURE_ANGLE_RAD", "PAPER_THETA_TOLERANCE_RAD", "PAPER_TE_S", "PAPER_TMAX_NM", "PAPER_BASE_TU_S",
           "PAPER_BASE_RELEASE_S", "PAPER_RELEASE_OFFSET_S", "PAPER_RIGID_TMAX_NM", "PAPER_SPEED_RANGE_MPS",
           "PAPER_E_HV_BAND_PERCENT"]
