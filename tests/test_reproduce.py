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
    tr = fs.simulate(options=STIFFENED).release_time_s
    assert tr != fs.simulate(options=PAPER).release_time_s
    rel = abs(tr - 0.140) / 0.140
    expected = C.HOLDS if rel <= 0.05 else C.PARTLY if rel <= 0.15 else C.NOT
    assert rows["base_release_time"][4] == expected
    assert f"{tr * 1e3:.1f} ms" in rows["base_release_time"][5]
    # every claim that reads only fig04, from its piece computed here on the stiffened grid
    sgrid = S.stiffened_grid(Grid.quick_grid())
    assert sgrid.shaft_model == "stiffened" and sgrid.options().shaft_model.value == "stiffened"
    fig = figures.BY_NAME["fig04"]
    fig04 = fig.assemble({s.name: s.compute(sgrid) for s in fig.pieces(sgrid)}, sgrid)
    by_id = {c.id: c for c in res.stiffened_claims}
    for cid in ("base_release_time", "base_posture", "release_timing"):
        direct = next(c for c in C.CLAIMS if c.id == cid).evaluate({"fig04": fig04})
        assert (direct.verdict, direct.model) == (by_id[cid].verdict, by_id[cid].model)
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
