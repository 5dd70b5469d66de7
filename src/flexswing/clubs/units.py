"""Fitting-shop units and the swingweight scale, converted to and from SI at the edges.

The numeric core works in SI; club builders measure in inches, grams, cycles per minute,
lbf in^2 and swingweight points. Each conversion is one exact factor here (the inch, the
pound-force and the kilogram-force by their definitions), so every layer converts the
same way.

Swingweight (the Lorythmic scale): the club's moment about a fulcrum 14 in from the butt,
in g in; A0 = 4,550 g in and one point is 50 g in, ten points a letter (A0 ... A9, B0 ...
G9): D0 = 6,050 g in, D2 = 6,150 g in.
"""

from __future__ import annotations

import math
import re

INCH_M = 0.0254
GRAM_KG = 1.0e-3
LBF_N = 4.4482216152605          # pound-force (0.45359237 kg x 9.80665 m/s^2)
KGF_N = 9.80665                  # kilogram-force
CPM_HZ = 1.0 / 60.0              # cycles per minute

SWINGWEIGHT_FULCRUM_M = 14.0 * INCH_M
SWINGWEIGHT_A0_GIN = 4550.0
SWINGWEIGHT_POINT_GIN = 50.0
SWINGWEIGHT_LETTERS = "ABCDEFG"

# Unit name -> factor to SI, by quantity. The names are those a CSV header carries.
LENGTH_UNITS = {"m": 1.0, "mm": 1.0e-3, "cm": 1.0e-2, "in": INCH_M}
MASS_UNITS = {"kg": 1.0, "g": GRAM_KG}
EI_UNITS = {"N m^2": 1.0, "N m2": 1.0, "Nm^2": 1.0, "Nm2": 1.0,
            "lbf in^2": LBF_N * INCH_M**2, "lbf in2": LBF_N * INCH_M**2,
            "kgf mm^2": KGF_N * 1.0e-6, "kgf mm2": KGF_N * 1.0e-6,
            "kgf m^2": KGF_N, "kgf m2": KGF_N}
MASS_PER_LENGTH_UNITS = {"kg/m": 1.0, "g/m": GRAM_KG, "g/mm": 1.0, "g/in": GRAM_KG / INCH_M, "g/cm": 0.1}


def gin_from_kgm(moment_kgm: float) -> float:
    """A moment of mass [kg m] in gram inches."""
    return moment_kgm / (GRAM_KG * INCH_M)


def kgm_from_gin(moment_gin: float) -> float:
    return moment_gin * GRAM_KG * INCH_M


def swingweight_points(moment_gin: float) -> float:
    """Points above A0 on the Lorythmic scale (D0 = 30, D2 = 32)."""
    return (moment_gin - SWINGWEIGHT_A0_GIN) / SWINGWEIGHT_POINT_GIN


def swingweight_label(moment_gin: float, decimals: int = 1) -> str:
    """'D2.0' for 6,150 g in; outside A0 to G9.9 the label says so ('below A0', 'above G9')."""
    points = round(swingweight_points(moment_gin), decimals)
    if not math.isfinite(points):
        return "n/a"
    if points < 0.0:
        return f"below A0 ({points:+.{decimals}f} points)"
    letter = int(points // 10)
    if letter >= len(SWINGWEIGHT_LETTERS):
        return f"above G9 ({points - 69:+.{decimals}f} points past G9)"
    return f"{SWINGWEIGHT_LETTERS[letter]}{points - 10 * letter:.{decimals}f}"


SWINGWEIGHT_SCALE = ("a swingweight on the Lorythmic scale, A0 to G9.9: a letter A to G and a digit 0 to 9, "
                     "optionally with decimals (D2, C9.5)")
_LABEL = re.compile(r"^\s*([A-Ga-g])\s*(\d(?:\.\d*)?)\s*$")


def gin_from_swingweight(label: str) -> float:
    """The moment [g in] of a swingweight such as 'D2', 'd2.5' or 'C9'; ValueError otherwise."""
    m = _LABEL.match(str(label))
    if not m:
        raise ValueError(f"swingweight {label!r} is not {SWINGWEIGHT_SCALE}")
    points = 10 * SWINGWEIGHT_LETTERS.index(m.group(1).upper()) + float(m.group(2))
    return SWINGWEIGHT_A0_GIN + SWINGWEIGHT_POINT_GIN * points


_HEADER_CELL = re.compile(r"^\s*(.*?)\s*\[\s*(.*?)\s*\]\s*$")


def split_header_cell(text: str) -> tuple[str, str | None]:
    """A CSV header cell as (column kind, unit): 'EI [lbf in^2]' -> ('ei', 'lbf in^2'); no brackets: unit None.

    The kind is lower case with spaces and dashes as underscores ('from-tip' -> 'from_tip').
    """
    m = _HEADER_CELL.match(text)
    kind = re.sub(r"[\s\-]+", "_", (m.group(1) if m else text).strip().lower())
    return kind, (m.group(2) if m else None)


def _normalise(unit: str) -> str:
    return re.sub(r"\s+", " ", unit.strip().replace("·", " ").replace("*", " ")).replace("²", "^2")


def factor(unit: str, table: dict[str, float], quantity: str) -> float:
    """The SI factor of a unit name in one of the tables above; ValueError naming the choices."""
    u = _normalise(unit)
    for name, f in table.items():
        if u == name or u.lower() == name.lower():
            return f
    raise ValueError(f"unknown unit [{unit}] for {quantity}: use one of " + ", ".join(f"[{k}]" for k in table))


__all__ = ["INCH_M", "GRAM_KG", "LBF_N", "KGF_N", "CPM_HZ", "SWINGWEIGHT_FULCRUM_M", "SWINGWEIGHT_A0_GIN",
           "SWINGWEIGHT_POINT_GIN", "SWINGWEIGHT_SCALE", "LENGTH_UNITS", "MASS_UNITS", "EI_UNITS", "MASS_PER_LENGTH_UNITS",
           "gin_from_kgm", "kgm_from_gin", "swingweight_points", "swingweight_label", "gin_from_swingweight",
           "factor", "split_header_cell"]
