"""flexswing.study.report: report.md, report.html (self-contained, links, details) and summary.json.
"""

from __future__ import annotations

import json
import re

from flexswing.study import claims as C
from flexswing.study import figures
from flexswing.study import stiffened as S

from flexswing.study.grid import Grid
from reproduction import _rows_as_dicts, _section, _section_rows


def test_report_claims_table_covers_every_claim(quick):
    out, _, _ = quick
    md = (out / "report.md").read_text()
    section = md.split("## Claims", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| ") and not line.startswith("| id ")]
    cells = [re.split(r"(?<!\\)\|", r) for r in rows]  # cells split on unescaped pipes
    ids = [c[1].strip() for c in cells]
    assert sorted(ids) == sorted(C.CLAIM_IDS) and len(ids) == len(set(ids))
    assert all(len(c) == 10 for c in cells)  # 8 columns: id, paper, verdict, evidence, model, criterion, reason, figure
    verdicts = [c[3].strip() for c in cells]
    assert set(verdicts) <= {C.HOLDS, C.PARTLY, C.NOT}
    assert all(c[4].strip() and "\n" not in c[4] for c in cells)   # one line of evidence each

def test_report_html_is_self_contained(quick):
    out, _, _ = quick
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == len(figures.FIGURE_NAMES)
    assert 'src="figures/' not in html
    for cid in C.CLAIM_IDS:
        assert cid in html

def test_report_html_renders_code_links_and_details(quick):
    """Backticks become <code>, every file is a relative link that exists, every claim has a verdict, one
    line of evidence and its details on demand, the criteria have names, units and a meaning."""
    import html as html_lib
    from html.parser import HTMLParser

    out, res, _ = quick
    page = (out / "report.html").read_text()
    assert "<code>flexswing reproduce</code>" in page
    assert "`" not in re.sub(r"<code>.*?</code>", "", page)
    hrefs = re.findall(r'href="([^"]+)"', page)
    for files in res.files.values():
        assert set(files) <= set(hrefs)
    for h in hrefs:
        if h.startswith("#"):
            assert f'id="{h[1:]}"' in page, h
        else:
            assert "://" not in h and not h.startswith("/") and (out / h).is_file(), h
    assert {"summary.json", "report.md", "stiffened/claims.csv"} <= set(hrefs)

    class Rows(HTMLParser):
        """The cells of the first table (the claims): text before any <details>, and the details' text."""
        def __init__(self):
            super().__init__()
            self.tables, self.rows, self.cell, self.in_details = 0, [], None, 0

        def handle_starttag(self, tag, attrs):
            if tag == "table":
                self.tables += 1
            elif tag == "tr" and self.tables == 1:
                self.rows.append([])
            elif tag in ("td", "th") and self.tables == 1:
                self.cell = {"text": "", "details": "", "class": dict(attrs).get("class")}
                self.rows[-1].append(self.cell)
            elif tag == "details":
                self.in_details += 1

        def handle_endtag(self, tag):
            if tag == "details":
                self.in_details -= 1
            elif tag in ("td", "th"):
                self.cell = None

        def handle_data(self, data):
            if self.cell is not None:
                self.cell["details" if self.in_details else "text"] += data

    parser = Rows()
    parser.feed(page)
    header, *rows = parser.rows
    assert [c["text"] for c in header] == ["id", "the paper says", "verdict", "evidence", "figure"]
    assert [r[0]["text"] for r in rows] == list(C.CLAIM_IDS)
    by_id = {c.id: c for c in res.claims}
    for r in rows:
        claim = by_id[r[0]["text"]]
        assert r[2]["text"] == claim.verdict and r[2]["class"] == "verdict"
        evidence = r[3]["text"].strip()
        assert evidence == claim.evidence and re.search(r"\d", evidence) and len(evidence) < 200
        assert "details" in r[3]["details"] and claim.criterion.split(" ")[0] in r[3]["details"]
        assert r[4]["text"] == claim.figure
    assert page.count("<details>") == 2 * len(C.CLAIM_IDS)   # the claims table and the stiffened table
    # the criteria: human names, values with units, a meaning; the code's name as code
    crit = page.split("<h2>Criteria</h2>", 1)[1].split("</table>", 1)[0]
    for key, value in C.CRITERIA.items():
        t = C.CRITERIA_TEXT[key]
        assert html_lib.escape(t.name) in crit and t.value_text(value) in crit and f"<code>{key}</code>" in crit
    assert "5 %" in crit and "0.04 rad" in crit

def test_summary_json_is_strict_and_has_claims(quick):
    out, res, _ = quick

    def no_nan(name):
        raise ValueError(f"{name} in summary.json")
    data = json.loads((out / "summary.json").read_text(), parse_constant=no_nan)
    assert set(data["headline"]["claims"]) == set(C.CLAIM_IDS)
    assert data["run"]["quick"] is True and data["run"]["workers"] == 2
    assert data["headline"]["base_case"]["release_time_s"] > 0

def test_stiffened_section_lists_every_claim_after_the_claims_table(quick):
    out, res, _ = quick
    md = (out / "report.md").read_text()
    assert md.index("\n## Claims\n") < md.index("\n## Under the stiffened shaft model\n") < md.index("\n## Energy budget\n")
    rows = _section_rows(md)
    assert list(rows) == list(C.CLAIM_IDS)
    linear = {c.id: c.verdict for c in res.claims}
    verdicts = {C.HOLDS, C.PARTLY, C.NOT}
    for cid, cells in rows.items():
        assert len(cells) == 7
        _, _, lin_v, lin_model, st_v, st_model, changed = cells
        assert lin_v == linear[cid]                       # the linear verdict is the claims table's
        # a verdict with its numbers, or not evaluated with the reason (swings beyond the model, a search bound)
        assert (st_v in verdicts and re.search(r"\d", st_model)) or (st_v == S.NOT_EVALUATED and st_model)
        assert changed == ("n/a" if st_v == S.NOT_EVALUATED else "yes" if st_v != lin_v else "no")
    n_changed = sum(c[6] == "yes" for c in rows.values())
    text = _section(md, "Under the stiffened shaft model")
    assert (f"{n_changed} of the {len(C.CLAIM_IDS)} verdicts change" in text if n_changed
            else "None of the" in text)
    html = (out / "report.html").read_text()
    assert "<h2>Under the stiffened shaft model</h2>" in html and html.count("<table>") == md.count("\n|---|")
    # the same table as CSV, beside the paper's data (not in it)
    table = _rows_as_dicts(out / "stiffened" / "claims.csv")
    assert [r["id [-]"] for r in table] == list(C.CLAIM_IDS)
    assert {r["id [-]"]: r["stiffened_verdict [-]"] for r in table} == {k: v[4] for k, v in rows.items()}
    assert [c.stiffened_verdict for c in res.stiffened] == [c.verdict for c in res.stiffened_claims]


def _without_images(html: str) -> str:
    return re.sub(r'src="data:image/png;base64,[^"]*"', "", html)


def test_the_stiffened_section_says_beyond_the_model_or_diverged_never_nan(quick):
    """The stiffened scoring printed "+nan %" for a diverged swing: every swing that left the model's validated
    range or diverged is named as such, counted, and left out of the scoring."""
    out, res, _ = quick
    md = (out / "report.md").read_text()
    section = _section(md, "Under the stiffened shaft model")
    html_section = _without_images((out / "report.html").read_text()).split("<h2>Under the stiffened shaft model</h2>")[1]
    html_section = html_section.split("<h2>Energy budget</h2>")[0]
    for text in (section, html_section, (out / "stiffened" / "claims.csv").read_text(),
                 (out / "stiffened" / "validity.csv").read_text()):
        assert not re.search(r"\bnan\b", text, re.IGNORECASE)
    assert not re.search(r"\bnan\b", md)          # a printed float NaN anywhere in the report
    # the count of swings beyond the model is stated, and it is the CSV's
    counts = _rows_as_dicts(out / "stiffened" / "validity.csv")
    stiff = [r for r in counts if r["shaft_model [-]"] == "stiffened"]
    total = sum(int(r["swings [-]"]) for r in stiff)
    beyond = sum(int(r["swings [-]"]) for r in stiff if r["validity [-]"] == "beyond the model")
    diverged = sum(int(r["swings [-]"]) for r in stiff if r["validity [-]"] == "diverged")
    assert beyond > 0 and diverged > 0     # the quick grids' stiffened base case is beyond the model (24 % tip)
    assert (f"Of the {total} swings the claims' pieces record on the stiffened model, {beyond} went beyond the model"
            in section and f" and {diverged} diverged" in section)
    # a claim resting on such swings says which and is not scored on them
    by_id = {c.id: c for c in res.stiffened_claims}
    assert by_id["release_timing"].verdict == S.NOT_EVALUATED
    assert "the release 20 ms later swing diverged" in by_id["release_timing"].reason


def test_no_stiffened_claim_quotes_a_search_bound_as_a_finding(quick):
    """stiffer_shifts_up quoted "Hv up to 107 m/s at Tmax 500 N m", the planner's search bound."""
    out, res, _ = quick
    bound = f"{Grid.quick_grid().bounds().tmax_max_nm:g} N m"
    for c in res.stiffened_claims:
        for text in (c.model, c.evidence, c.reason):
            for m in re.finditer(re.escape(bound), text):
                assert "search bound" in text[max(0, m.start() - 60):m.end() + 5], (c.id, text)
    c = next(c for c in res.stiffened_claims if c.id == "stiffer_shifts_up")
    assert c.verdict == S.NOT_EVALUATED and "Hv up to" not in c.model + c.reason and "no top" in c.reason
    rows = _rows_as_dicts(out / "stiffened" / "claims.csv")
    assert next(r for r in rows if r["id [-]"] == "stiffer_shifts_up")["stiffened_model [-]"] == c.reason
