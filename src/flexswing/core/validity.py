"""Where each shaft model was shown to hold, and the warnings a swing outside that range gets.

The ranges come from the validation against the geometrically exact engine
(docs/validation.md): a model is trusted where its Hv, theta_im and release time stayed
within the validation's targets of the exact engine's. A swing is judged by its largest
tip deflection (as a fraction of the shaft length) and its largest tip slope up to impact,
which every result reports (``max_tip_deflection_m``, ``max_tip_slope_rad``). Pure
functions of numbers: no I/O.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

from flexswing.core.specs import ShaftModel


@dataclass(frozen=True)
class ValidRange:
    """The largest tip deflection (fraction of the shaft length) and tip slope [rad] a model was shown to hold at."""

    max_tip_deflection_fraction: float
    max_tip_slope_rad: float
    shown_by: str


# docs/validation.md, "Where each model holds" (scripts/validation.py): for each modal model the
# largest tip deflection and slope (the model's own, up to impact) below which every validation
# swing met the targets against the exact engine (Hv within 0.2 %, theta_im within 3e-3 rad,
# release within 0.5 ms), rounded up to two figures (so that the validation's own swings do not
# warn) and still below the first swing that failed; for the exact engine the largest at which
# its discretisation was shown converged (16 elements at 50 us against 32 at 25 us), likewise.
VALID_RANGES: Mapping[ShaftModel, ValidRange] = MappingProxyType({
    ShaftModel.LINEAR: ValidRange(0.011, 0.017, "within the targets of the exact engine up to 1.1 % tip deflection "
                                                "(EI 1280 at the base torque); fails from 2.7 % (EI 640: Hv -0.9 %)"),
    ShaftModel.STIFFENED: ValidRange(0.15, 0.23, "within the targets of the exact engine up to 14.9 % tip deflection "
                                                   "(EI 80 planned for 42 m/s); fails from 15.5 % (a 60 N m short "
                                                   "pulse: Hv -0.9 %)"),
    ShaftModel.EXACT: ValidRange(0.33, 0.51, "geometrically exact; its discretisation shown converged (Hv 1.5e-5) "
                                               "up to 32.9 % tip deflection and 0.506 rad tip slope"),
})


def validity_warnings(shaft_model: ShaftModel, max_tip_deflection_m: float, max_tip_slope_rad: float,
                      shaft_length_m: float) -> tuple[str, ...]:
    """The warnings for a swing whose largest tip deflection and slope are given (empty when in range)."""
    rng = VALID_RANGES[ShaftModel(shaft_model)]
    out: list[str] = []
    name = ShaftModel(shaft_model).value
    if math.isfinite(max_tip_deflection_m) and max_tip_deflection_m > rng.max_tip_deflection_fraction * shaft_length_m:
        out.append(f"the tip deflection reached {max_tip_deflection_m:.3f} m "
                   f"({100 * max_tip_deflection_m / shaft_length_m:.1f} % of the shaft), beyond the "
                   f"{100 * rng.max_tip_deflection_fraction:.3g} % the {name} model was validated to"
                   + ("" if shaft_model is ShaftModel.EXACT else "; try --shaft-model exact"))
    if math.isfinite(max_tip_slope_rad) and max_tip_slope_rad > rng.max_tip_slope_rad:
        out.append(f"the tip slope reached {max_tip_slope_rad:.3f} rad, beyond the {rng.max_tip_slope_rad:g} rad "
                   f"the {name} model was validated to")
    return tuple(out)


__all__ = ["ValidRange", "VALID_RANGES", "validity_warnings"]
