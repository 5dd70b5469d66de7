"""flexswing.study.claims: one registered function per claim, with its reasons and criterion; verdicts follow the data.
"""

from __future__ import annotations

import copy
import json
import math

import pytest

from flexswing.study import claims as C
from flexswing.study import figures
from flexswing.study.base import FigureData, Piece
from flexswing.study.grid import Grid



def test_claims_have_reasons_and_criteria(quick):
    _, res, _ = quick
    assert [c.id for c in res.claims] == list(C.CLAIM_IDS)
    for c in res.claims:
        assert c.verdict in (C.HOLDS, C.PARTLY, C.NOT)
        assert c.criterion and c.model and c.paper
        assert c.figure in figures.FIGURE_NAMES
        if c.verdict != C.HOLDS:
            assert c.reason

def test_every_claim_is_one_registered_function_on_a_known_figure():
    assert C.CLAIM_IDS == tuple(c.check.__name__ for c in C.CLAIMS)
    assert {c.figure for c in C.CLAIMS} <= set(figures.FIGURE_NAMES)
    with pytest.raises(ValueError, match="twice"):
        C.claim(C.CLAIM_IDS[0], "fig04", "again")(lambda figs: None)

def test_verdicts_follow_the_data(quick):
    out, _, _ = quick
    grid = Grid.quick_grid()
    pieces = {}
    for s in figures.piece_specs(grid):
        rec = json.loads((out / "cache" / f"{s.name}.json").read_text())
        pieces[s.name] = Piece(rec["piece"], rec["tables"], rec["meta"])
    figs = {f.name: f.assemble({p: pieces[p] for p in f.piece_names(grid)}, grid) for f in figures.FIGURES}
    before = {c.id: c.verdict for c in C.evaluate_claims(figs)}
    changed = copy.deepcopy(figs)
    changed["fig04"].meta["cases"]["base"]["swings"]["zero_crossing"]["release_time_s"] = 0.140
    changed["fig04"].meta["cases"]["base"]["swings"]["zero_crossing"]["theta_im_rad"] = 1.5 * math.pi + 0.01
    for d in changed["fig07"].meta["per_ei"].values():
        d["hv_vs_tmax_fit"]["r_squared"] = 0.5
    after = {c.id: c.verdict for c in C.evaluate_claims(changed)}
    assert after["base_release_time"] == C.HOLDS and after["base_posture"] == C.HOLDS
    assert after["hv_linear_tmax"] == C.NOT
    assert before["base_posture"] == C.NOT  # theta_im = 2.93 rad in the model's base case


def _fig07(**flags) -> dict:
    """fig07's figure data for stiffer_shifts_up: three EI whose first rising stretch peaks at 500 N m."""
    per = {}
    for k, ei in enumerate(("70", "90", "110")):
        per[ei] = {"stretch_peak_hv_mps": 107.0 - k, "stretch_peak_tmax_nm": 500.0, "tmax_search_bound_nm": 500.0,
                   "curve_points": 25, "curve_points_beyond_model": 8, "stretch_peak_at_search_bound": False,
                   "stretch_peak_at_model_edge": False, "whole_stretch_reaches_search_bound": True,
                   "first_beyond_model": {"tmax_nm": 340.0, "head_speed_mps": 80.0, "validity": "beyond the model"},
                   **flags}
    return {"fig07": FigureData("fig07", "", "", {}, {"per_ei": per})}


def test_a_stretch_top_at_the_search_bound_or_the_models_edge_is_no_finding():
    """stiffer_shifts_up quoted Hv 107 m/s at Tmax 500 N m, the planner's search bound: not scored, and no Hv quoted."""
    check = next(c for c in C.CLAIMS if c.id == "stiffer_shifts_up").check
    for flags, words in (({"stretch_peak_at_search_bound": True}, "search bound (Tmax 500 N m"),
                         ({"stretch_peak_at_model_edge": True}, "leave the model's validated range")):
        with pytest.raises(C.NotScored) as exc:
            check(_fig07(**flags))
        assert words in str(exc.value) and "107" not in str(exc.value) and "nan" not in str(exc.value)
    assert check(_fig07()).verdict == C.NOT   # the same tops, found within the search and the model: scored


def test_a_case_whose_swing_diverged_is_left_out_by_name_not_scored_as_nan():
    ok = {"validity": "within the model", "scored": True, "max_tip_deflection_fraction": 0.1}
    bad = {"validity": "diverged", "scored": False, "max_tip_deflection_fraction": 0.61}
    cases = {"base": {"swings": {"early": ok, "late": bad}}, "posture": {"swings": {"early": ok, "late": ok}}}
    kept, left_out = C.scored_cases(cases, ("early", "late"))
    assert [n for n, _ in kept] == ["posture"]
    assert left_out == ["base left out: the release 20 ms later swing diverged (tip deflection 61 % of the shaft)"]
    with pytest.raises(C.NotScored, match="base left out"):
        C.require_scored(cases, ("late",))
    with pytest.raises(C.NotScored, match="every swing it rests on"):
        C.scored_cases({"base": cases["base"]}, ("late",))
    # the paper's pieces, recorded before validity was: every swing scored
    assert C.scored_cases({"base": {"swings": {"late": {}}}}, ("late",))[1] == []
