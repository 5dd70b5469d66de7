"""The clubs of the reproduction, as JSON-able specs (part of the cache keys), and their facts."""

from __future__ import annotations

from typing import Any, Mapping

from flexswing.core.specs import Club


def club_by_masses(ei_nm2: float) -> dict:
    """The paper's lightest club (0.075 kg shaft, 0.20 kg head) with this EI."""
    return {"kind": "masses", "shaft_ei_nm2": float(ei_nm2)}


def club_by_ic(ic_kgm2: float, ei_nm2: float, shaft_mass_kg: float = 0.075) -> dict:
    """A club given by Ic about the shaft root (solid-sphere head solved for)."""
    return {"kind": "ic", "ic_kgm2": float(ic_kgm2), "shaft_ei_nm2": float(ei_nm2), "shaft_mass_kg": float(shaft_mass_kg)}


def make_club(spec: Mapping[str, Any]) -> Club:
    """The Club a spec describes."""
    if spec["kind"] == "masses":
        return Club(shaft_ei_nm2=spec["shaft_ei_nm2"])
    if spec["kind"] == "ic":
        return Club.from_moment_of_inertia(spec["ic_kgm2"], shaft_mass_kg=spec["shaft_mass_kg"],
                                           shaft_ei_nm2=spec["shaft_ei_nm2"])
    raise ValueError(f"unknown club spec kind {spec['kind']!r}")


def club_info(club: Club) -> dict[str, float]:
    """The club's masses, stiffness, lengths and Ic, for the tables."""
    return {"shaft_ei_nm2": club.shaft_ei_nm2, "shaft_mass_kg": club.shaft_mass_kg,
            "head_mass_kg": club.head_mass_kg, "head_radius_m": club.head_radius_m,
            "shaft_length_m": club.shaft_length_m, "ic_kgm2": club.moment_of_inertia_kgm2}


__all__ = ["club_by_masses", "club_by_ic", "make_club", "club_info"]
