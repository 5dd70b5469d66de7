"""flexswing.study.claims: one registered function per claim, with its reasons and criterion; verdicts follow the data.
"""

from __future__ import annotations

import copy
import json
import math

import pytest

from flexswing.study import claims as C
from flexswing.study import figures
from flexswing.study.base import Piece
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
