"""The club's delivery at impact in a fitter's words: one swing's (:attr:`SwingResult.delivery`) and
a batch's (the batched loop's rows), made by one function (:func:`delivery_of`), with the keys,
units and table forms the JSON, the sweeps and the tables use. Light (numpy only), so that a
sweep's column names need no kernel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

from flexswing.common.numerics import finite_float


def float_or_nan(value) -> float:
    """A JSON number as a float, null (None) as NaN."""
    return math.nan if value is None else float(value)


@dataclass(frozen=True)
class Delivery:
    """The club's delivery at impact in a fitter's words, in SI (NaN where not reached).

    ``lead_deflection_m``: the tip's deflection at impact, + lead (ahead of the straight shaft
    in the swing's direction), - lag. ``shaft_loft_change_rad``: the tip's slope at impact
    (against the straight shaft), read as the loft the shaft's bend adds (+, the tip turned
    forward, as in lead) or takes away (-) in the swing plane; the model is planar, so the
    head's droop and the face's rotation are not in it. ``kick_speed_mps``: the tip's velocity
    relative to the rigid club at impact, the rate of the tip deflection (perpendicular to the
    shaft; + toward lead), whose magnitude is the kick's speed. ``max_lag_m``: the magnitude of
    the most negative (lag) tip deflection from the start to the release (0 when the shaft
    never lags; from the samples), at ``max_lag_time_s`` (NaN then); for a swing that never
    released, up to the impact (or over the whole run without one). ``release_to_impact_s``: impact minus release time.
    :meth:`summary` gives them in the units and keys of the JSON (mm, deg).
    """

    lead_deflection_m: float = math.nan
    shaft_loft_change_rad: float = math.nan
    kick_speed_mps: float = math.nan
    max_lag_m: float = math.nan
    max_lag_time_s: float = math.nan
    release_to_impact_s: float = math.nan

    def summary(self) -> dict[str, float | None]:
        """The figures under their JSON keys, in mm, deg, m/s and s (None where NaN)."""
        return {key: finite_float(getattr(self, name) * scale) for key, (name, scale) in DELIVERY_KEYS.items()}

    def columns(self) -> dict[str, np.ndarray]:
        """The figures under their JSON keys and units as float arrays (NaN kept): the columns of a
        Delivery of arrays over swings (:func:`delivery_of` of the batched loop's read-outs)."""
        return {key: np.asarray(getattr(self, name), dtype=float) * scale for key, (name, scale) in DELIVERY_KEYS.items()}

    @classmethod
    def from_summary(cls, data: Mapping[str, Any]) -> "Delivery":
        """Inverse of :meth:`summary` (a key absent or None reads as NaN)."""
        return cls(**{name: float_or_nan(data.get(key)) / scale for key, (name, scale) in DELIVERY_KEYS.items()})


def delivery_of(impact: Mapping[str, Any], least_tip_deflection_m, least_tip_deflection_time_s,
                release_time_s, impact_time_s) -> Delivery:
    """The delivery from what a run found, for one swing (numbers) or many (arrays over swings,
    a Delivery of arrays): ``impact`` the tip's figures at impact under their history names
    (``tip_deflection_m``, ``tip_slope_rad``, ``tip_deflection_rate_mps``: a swing's impact row,
    or :func:`~flexswing.simulator.histories.tip_readouts` of the batched loop's impact states;
    an absent name is NaN), the most negative tip deflection at the samples up to the release
    (up to the impact for a swing not released before it, over the run without either) and its
    time, and the release (as the result keeps it) and impact times. The shaft never lagging
    there is a largest lag of 0 at no time (NaN); no sample at all, NaN."""
    least = np.asarray(least_tip_deflection_m, dtype=float)
    lagging = least < 0.0
    max_lag = np.where(lagging, -least, np.where(np.isnan(least), np.nan, 0.0))
    lag_time = np.where(lagging, least_tip_deflection_time_s, np.nan)
    nan = math.nan
    figures = dict(lead_deflection_m=impact.get("tip_deflection_m", nan),
                   shaft_loft_change_rad=impact.get("tip_slope_rad", nan),
                   kick_speed_mps=impact.get("tip_deflection_rate_mps", nan), max_lag_m=max_lag, max_lag_time_s=lag_time,
                   release_to_impact_s=np.subtract(impact_time_s, release_time_s))
    return Delivery(**{name: float(v) if np.ndim(v) == 0 else np.asarray(v, dtype=float)
                       for name, v in figures.items()})


# JSON key -> (Delivery field, the factor from SI to the key's unit)
DELIVERY_KEYS: Mapping[str, tuple[str, float]] = MappingProxyType({
    "lead_deflection_mm": ("lead_deflection_m", 1.0e3),
    "shaft_loft_change_deg": ("shaft_loft_change_rad", 180.0 / math.pi),
    "kick_speed_mps": ("kick_speed_mps", 1.0),
    "max_lag_mm": ("max_lag_m", 1.0e3),
    "max_lag_time_s": ("max_lag_time_s", 1.0),
    "release_to_impact_s": ("release_to_impact_s", 1.0),
})

# The delivery's columns in a table of swings (simulate_many, a sweep's rows), in the JSON's keys and units.
DELIVERY_COLUMNS = tuple(DELIVERY_KEYS)

# How a table shows each figure: JSON key -> (words, short heading, unit shown, factor from the key's unit, format)
DELIVERY_SHOWN: Mapping[str, tuple[str, str, str, float, str]] = MappingProxyType({
    "lead_deflection_mm": ("lead deflection", "lead", "mm", 1.0, "+.1f"),
    "shaft_loft_change_deg": ("loft change", "loft", "deg", 1.0, "+.2f"),
    "kick_speed_mps": ("kick speed", "kick", "m/s", 1.0, "+.2f"),
    "max_lag_mm": ("largest lag", "max lag", "mm", 1.0, ".1f"),
    "max_lag_time_s": ("largest lag at", "at", "ms", 1.0e3, ".1f"),
    "release_to_impact_s": ("release to impact", "rel-imp", "ms", 1.0e3, ".1f"),
})


def delivery_cell(key: str, value: float | None) -> str:
    """One delivery figure (under its JSON key, in the key's unit) as a table shows it: in
    :data:`DELIVERY_SHOWN`'s unit and format, "-" where there is none (None or NaN)."""
    _, _, _, factor, spec = DELIVERY_SHOWN[key]
    return "-" if value is None or not math.isfinite(value) else format(value * factor, spec)


__all__ = ["Delivery", "DELIVERY_KEYS", "DELIVERY_COLUMNS", "DELIVERY_SHOWN", "delivery_cell", "delivery_of"]
