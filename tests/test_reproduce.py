"""The reproduction's claims on the stiffened shaft model (flexswing.study.stiffened) against an independent
evaluation. The rest of the reproduction's tests are in the files of its modules: test_runner, test_figures,
test_figNN, test_claims, test_report, test_cli_reproduce (the quick run they read is conftest's ``quick``).
"""

from __future__ import annotations

import pytest

from flexswing.study import claims as C
from flexswing.study import figures
from flexswing.study import stiffened as S
from flexswing.study.grid import Grid
import flexswing as fs

from reproduction import PAPER, STIFFENED, _section_rows


def test_stiffened_verdicts_equal_an_independent_evaluation(quick):
    """The base case on the stiffened model by simulate(), and the fig04 claims from a freshly computed piece."""
    out, res, _ = quick
    rows = _section_rows((out / "report.md").read_text())
    # base_release_time from one direct swing and the claim's criterion
    direct = fs.simulate(options=STIFFENED)
    tr = direct.release_time_s
    assert tr != fs.simulate(options=PAPER).release_time_s
    rel = abs(tr - 0.140) / 0.140
    expected = C.HOLDS if rel <= 0.05 else C.PARTLY if rel <= 0.15 else C.NOT
    if direct.warnings:   # beyond the stiffened model's validated range: not scored, and the report says so
        assert rows["base_release_time"][4] == S.NOT_EVALUATED and "beyond the model" in rows["base_release_time"][5]
    else:
        assert rows["base_release_time"][4] == expected
        assert f"{tr * 1e3:.1f} ms" in rows["base_release_time"][5]
    # every claim that reads only fig04, from its piece computed here on the stiffened grid
    sgrid = S.stiffened_grid(Grid.quick_grid())
    assert sgrid.shaft_model == "stiffened" and sgrid.options().shaft_model.value == "stiffened"
    fig = figures.BY_NAME["fig04"]
    fig04 = fig.assemble({s.name: s.compute(sgrid) for s in fig.pieces(sgrid)}, sgrid)
    by_id = {c.id: c for c in res.stiffened_claims}
    fresh = {c.id: c for c in S.evaluate_available({"fig04": fig04})}
    for cid in ("base_release_time", "base_posture", "release_timing"):
        direct = fresh[cid]
        assert (direct.verdict, direct.model, direct.reason) == (by_id[cid].verdict, by_id[cid].model,
                                                                 by_id[cid].reason)
        assert rows[cid][4] == direct.verdict

def test_compare_and_sentence():
    lin = [C.Claim("a", "pa", "1 m/s", C.HOLDS, "", "", "fig04"), C.Claim("b", "pb", "2 m/s", C.NOT, "", "", "fig05"),
           C.Claim("c", "pc", "3 m/s", C.PARTLY, "", "", "fig07")]
    st = [C.Claim("a", "pa", "1.5 m/s", C.PARTLY, "", "", "fig04"), C.Claim("b", "pb", "2 m/s", C.NOT, "", "", "fig05"),
          C.Claim("c", "pc", "", S.NOT_EVALUATED, "", "fig07: piece failed", "fig07")]
    ch = S.compare(lin, st)
    assert [c.changed for c in ch] == [True, False, None]
    assert ch[2].stiffened_model == "fig07: piece failed"
    assert S.changes_sentence(ch) == ("1 of the 3 verdicts changes under the stiffened shaft model: a (holds -> "
                                      "partly); 1 could not be evaluated (c).")
    assert S.changes_sentence(ch[1:2]) == "None of the 1 verdicts changes under the stiffened shaft model."
    assert S.changes_table(ch)["changed [-]"] == ["yes", "no", "n/a"]
    with pytest.raises(ValueError):
        S.compare(lin, st[:2])


def test_claims_not_scored_and_the_swings_beyond_the_model_are_said():
    from flexswing.study.base import FigureData, Piece
    from flexswing.study import base
    # a claim with nothing within the model's range to rest on is not evaluated, with the reason, not a NaN
    figs = {"fig07": FigureData("fig07", "", "", {}, {"per_ei": {"70": {
        "stretch_peak_at_search_bound": True, "tmax_search_bound_nm": 500.0, "stretch_peak_hv_mps": 107.2}}})}
    by_id = {c.id: c for c in S.evaluate_available(figs)}
    c = by_id["stiffer_shifts_up"]
    assert c.verdict == S.NOT_EVALUATED and "search bound" in c.reason and "107" not in c.reason + c.model
    # the swings each piece records, by validity; the sentence and the CSV table count them
    within = {"validity": base.WITHIN_MODEL, "scored": True}
    beyond = {"validity": base.BEYOND_MODEL, "scored": False}
    diverged = {"validity": "diverged", "scored": False}
    pieces = {"release": Piece("release", {}, {"cases": {"base": {"swings": {"a": within, "b": diverged},
                                                                  "sweep_validity": [within, beyond, diverged]}}}),
              "planner": Piece("planner", {}, {"plan_validity": [within, None, beyond]}),
              "rigid": Piece("rigid", {}, {"cases": {}})}
    counts = S.validity_counts(pieces)
    assert counts == {"release": {base.BEYOND_MODEL: 1, "diverged": 2, base.WITHIN_MODEL: 2},
                      "planner": {base.BEYOND_MODEL: 1, base.WITHIN_MODEL: 1}}
    text = S.validity_sentence({"release": {base.BEYOND_MODEL: 5}}, counts)
    assert text.startswith("Of the 7 swings the claims' pieces record on the stiffened model, 2 went beyond the "
                           "model (their largest tip deflection above 15 % of the shaft or tip slope above 0.23 rad")
    assert "and 2 diverged (release 2 diverged)." in text
    assert "(5 of its 5 beyond its own validated range)" in text and "nan" not in text
    tab = S.validity_table({"release": {base.BEYOND_MODEL: 5}}, counts)
    assert tab["shaft_model [-]"].count("stiffened") == 5 and sum(tab["swings [-]"]) == 12
