"""report.md, a self-contained report.html (figures embedded as base64 PNG) and summary.json's headline.

Both reports are rendered from one list of blocks (heading, paragraph, table, figure,
list), so the two say the same thing. Nothing here computes: the numbers come from the
figures (:mod:`flexswing.study.figures`, which also write the notes under each figure), the
verdicts from :mod:`flexswing.study.claims`.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path
from typing import Any, Mapping, Sequence

from .base import FigureData, num_text
from .claims import CRITERIA, CRITERIA_TEXT, HOLDS, NOT, PARTLY, Claim
from .figures import FIGURES
from .grid import Grid
from .paper import PAPER_BASE_TU_S, PAPER_SPEED_RANGE_MPS, PAPER_TE_S, PAPER_TMAX_NM
from .stiffened import NOT_EVALUATED, VerdictChange, changes_sentence, validity_sentence

# (grey: a claim not evaluated, its swings beyond the model's validated range or its piece failed)
VERDICT_COLOUR = {HOLDS: "#d9f2d9", PARTLY: "#fff2cc", NOT: "#f8d7da", NOT_EVALUATED: "#e6e6e6"}


# --- blocks --------------------------------------------------------------------------------
# Text in blocks is plain text with two marks, which markdown reads as they are and the HTML renders:
# `code` (<code>) and [text](relative/path) (a link).
def _h(level: int, text: str) -> tuple:
    return ("h", level, text)


def _p(text: str) -> tuple:
    return ("p", text)


def _ul(items: Sequence[str]) -> tuple:
    return ("ul", list(items))


def _table(header: Sequence[str], rows: Sequence[Sequence[str]], verdict_col: int | Sequence[int] | None = None,
           fold: tuple[int, Sequence[int], str] | None = None, anchor_col: int | None = None) -> tuple:
    """A table. ``fold = (into, columns, summary)``: in the HTML, ``columns`` leave the table and open on
    demand in a <details> (headed ``summary``) in column ``into`` of the same row; markdown keeps every
    column. ``anchor_col``: that column's values are the ids of the report's figures (HTML links to them)."""
    return ("table", list(header), [list(r) for r in rows], verdict_col, fold, anchor_col)


def _figure(name: str, title: str, caption: str, files: Sequence[str]) -> tuple:
    return ("figure", name, title, caption, list(files))


def _md_cell(s: str) -> str:
    return str(s).replace("|", "\\|").replace("\n", " ")


def to_markdown(blocks: Sequence[tuple]) -> str:
    out: list[str] = []
    for b in blocks:
        kind = b[0]
        if kind == "h":
            out.append("#" * b[1] + " " + b[2])
        elif kind == "p":
            out.append(b[1])
        elif kind == "ul":
            out.append("\n".join(f"- {item}" for item in b[1]))
        elif kind == "table":
            header, rows = b[1], b[2]
            lines = ["| " + " | ".join(_md_cell(h) for h in header) + " |",
                     "|" + "|".join("---" for _ in header) + "|"]
            lines += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in rows]
            out.append("\n".join(lines))
        elif kind == "figure":
            _, name, title, caption, files = b
            png = next(f for f in files if f.endswith(".png"))
            links = ", ".join(f"[{Path(f).name}]({f})" for f in files if not f.endswith(".png"))
            out.append(f"![{title}]({png})\n\n*{caption}* Files: [{Path(png).name}]({png}), {links}.")
        out.append("")
    return "\n".join(out)


_CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; max-width: 1200px; margin: 2em auto;
       padding: 0 1em; color: #222; line-height: 1.45; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.35em 0.5em; vertical-align: top; text-align: left; }
th { background: #eee; }
td.verdict { white-space: nowrap; font-weight: 600; }
figure { margin: 1.5em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
code { background: #f4f4f4; padding: 0 0.2em; font-size: 0.95em; }
details { margin-top: 0.3em; }
details summary { cursor: pointer; color: #1f4e99; }
details dl { margin: 0.3em 0 0 0; }
details dt { font-weight: 600; margin-top: 0.3em; }
details dd { margin-left: 1em; }
"""

_CODE = re.compile(r"`([^`]+)`")
_LINK = re.compile(r"\[([^\[\]]+)\]\(([^()\s]+)\)")


def inline_html(text: str) -> str:
    """Plain block text as HTML: escaped, `code` as <code>, [text](path) as a link."""
    e = html.escape
    out, pos = [], 0
    s = str(text)
    for m in _CODE.finditer(s):
        out.append(_LINK.sub(lambda k: f'<a href="{k.group(2)}">{k.group(1)}</a>', e(s[pos:m.start()])))
        out.append(f"<code>{e(m.group(1))}</code>")
        pos = m.end()
    out.append(_LINK.sub(lambda k: f'<a href="{k.group(2)}">{k.group(1)}</a>', e(s[pos:])))
    return "".join(out)


def _html_table(header: Sequence[str], rows: Sequence[Sequence[str]], vcol, fold, anchor_col) -> str:
    vcols = set() if vcol is None else {vcol} if isinstance(vcol, int) else set(vcol)
    into, folded, summary = fold if fold is not None else (None, (), "")
    folded = set(folded)
    shown = [j for j in range(len(header)) if j not in folded]
    t = ["<table><thead><tr>" + "".join(f"<th>{inline_html(header[j])}</th>" for j in shown) + "</tr></thead><tbody>"]
    for r in rows:
        cells = []
        for j in shown:
            c = str(r[j])
            attrs = ""
            if j in vcols and c in VERDICT_COLOUR:
                attrs = f' class="verdict" style="background:{VERDICT_COLOUR[c]}"'
            body = f'<a href="#{html.escape(c)}">{html.escape(c)}</a>' if j == anchor_col else inline_html(c)
            if j == into:
                items = "".join(f"<dt>{inline_html(header[k])}</dt><dd>{inline_html(r[k])}</dd>"
                                for k in sorted(folded) if str(r[k]).strip() not in ("", "-"))
                if items:
                    body += f"<details><summary>{html.escape(summary)}</summary><dl>{items}</dl></details>"
            cells.append(f"<td{attrs}>{body}</td>")
        t.append("<tr>" + "".join(cells) + "</tr>")
    t.append("</tbody></table>")
    return "".join(t)


def to_html(blocks: Sequence[tuple], out_dir: Path, title: str) -> str:
    """One self-contained page: the figures embedded as base64 PNG, every other file a relative link."""
    e = html.escape
    body: list[str] = []
    for b in blocks:
        kind = b[0]
        if kind == "h":
            body.append(f"<h{b[1]}>{inline_html(b[2])}</h{b[1]}>")
        elif kind == "p":
            body.append(f"<p>{inline_html(b[1])}</p>")
        elif kind == "ul":
            body.append("<ul>" + "".join(f"<li>{inline_html(i)}</li>" for i in b[1]) + "</ul>")
        elif kind == "table":
            body.append(_html_table(*b[1:]))
        elif kind == "figure":
            _, name, ftitle, caption, files = b
            png = next(f for f in files if f.endswith(".png"))
            data = base64.b64encode((out_dir / png).read_bytes()).decode("ascii")
            links = ", ".join(f'<a href="{e(f)}">{e(Path(f).name)}</a>' for f in files)
            body.append(f'<figure id="{e(name)}"><img alt="{e(ftitle)}" src="data:image/png;base64,{data}">'
                        f"<figcaption>{inline_html(caption)} Files: {links}.</figcaption></figure>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{e(title)}</title><style>{_CSS}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


# --- content -------------------------------------------------------------------------------
def _energy_rows(figs: Mapping[str, FigureData]) -> list[list[str]]:
    cases = figs["fig04"].meta["cases"]
    labels = (("shoulder_work_by_tu_j", "shoulder work done by the end of the torque, Tu [J]"),
              ("arm_turn_by_tu_rad", "arm rotation by Tu [rad]"),
              ("shoulder_work_total_j", "shoulder work up to impact [J]"),
              ("gravity_energy_released_j", "gravity energy released, start to impact [J]"),
              ("kinetic_energy_at_impact_j", "kinetic energy of robot and club at impact [J]"),
              ("head_translational_energy_at_impact_j", "head's translational energy at impact, Mp Hv^2 / 2 [J]"),
              ("max_strain_energy_j", "largest strain energy of the shaft before impact [J]"),
              ("strain_energy_at_release_j", "strain energy at release [J]"),
              ("head_energy_at_35_mps_j", "a 0.20 kg head at 35 m/s [J]"))
    return [[lab, num_text(cases["base"]["energy"][k], ".3g"), num_text(cases["posture"]["energy"][k], ".3g")]
            for k, lab in labels]


def _energy_text(figs: Mapping[str, FigureData]) -> str:
    base = figs["fig04"].meta["cases"]["base"]
    mp = base["club"]["head_mass_kg"]
    lo, hi = PAPER_SPEED_RANGE_MPS
    e = base["energy"]
    tu = f"{base['torque']['tu_s'] * 1e3:g} ms"
    return (f"Where the energy of the head comes from, for the base case (Tu {tu}) and for the posture-meeting swing "
            f"at the same Tmax {base['torque']['tmax_nm']:g} N m. The paper's {lo:g}-{hi:g} m/s range needs a head "
            f"energy of {0.5 * mp * lo ** 2:.0f}-{0.5 * mp * hi ** 2:.0f} J ({mp:g} kg head) alone, while by the end "
            f"of the {tu} pulse the shoulder has done {e['shoulder_work_by_tu_j']:.0f} J and gravity gives "
            f"{e['gravity_energy_released_j']:.0f} J up to impact: the paper's speeds need a longer pulse (or more "
            f"torque) in this model.")


CHOICES = (
    "Every swing here runs the paper's linear shaft model (`SimulationOptions(shaft_model='linear')`). "
    "Base case = `flexswing.simulate()` defaults otherwise: the lightest club by masses (0.075 kg shaft, 0.20 kg "
    "head, EI 80 N m^2), which has Ic = 0.2352 kg m^2 about the shaft root by the package's definition (the paper "
    f"quotes 0.227); Tmax {PAPER_TMAX_NM:g} N m, Tu {PAPER_BASE_TU_S * 1e3:g} ms, Te {PAPER_TE_S * 1e3:g} ms; RK4 at "
    "1 ms, two modes, shaft statically bent at the start; release at the first negative-to-positive zero crossing "
    "of the tip deflection.",
    "Posture-meeting counterpart: the same club and Tmax with the Tu that meets theta_im = 3 pi/2, taken from "
    "`flexswing.calibrate` on a one-point Tmax grid (the smallest Tu on the rising branch, as in the calibration "
    "curve).",
    "Rigid shaft: `SimulationOptions(n_modes=0)`, released at the flexible swing's release time (`ReleaseAtTime`); "
    "the matching Tmax (same Tu, Te and release time) by a scan of Tmax and Brent's method, starting from "
    f"{PAPER_TMAX_NM:g} N m in the direction that closes the gap.",
    "Figs. 7, 9: `Club(shaft_ei_nm2=EI)`, light club masses. Figs. 8, 10: `Club.from_moment_of_inertia(Ic, "
    "shaft_mass_kg=0.075, shaft_ei_nm2=70)`, solid-sphere head. Fig. 11, 12: `Club(shaft_ei_nm2=100)`.",
    f"Tu sweeps run from 50 ms (Tu cannot be shorter than the {PAPER_TE_S * 1e3:g} ms plateau) to 600 ms; NaN where "
    "theta1 = theta2 was not reached.",
    "Fitted lines (Figs. 7, 8) use the planner's fit points: the first stretch of the posture curve where Hv rises "
    f"with Tmax, Hv within 32-43 m/s. Fig. 10 (a) fits Hv(Tu) at Tmax {PAPER_TMAX_NM:g} N m within +-30 ms of the Tu "
    "that meets the posture condition; (b) shows the planner's Tu(Hv) line, and marks the posture points past the "
    "first rising stretch (a second Tu branch) without fitting them.",
    "Verdicts are computed from the data by the criteria in the table below; where a claim concerns the base case and "
    "the posture-meeting swing, both are scored and combined (both hold: holds; neither: does not hold; else partly).",
    "CSV files: one row per point, the unit in every column name (`tu [s]`, `head_speed [m/s]`); numbers to 12 "
    "significant digits (no float noise: a time is written 0.009, not 0.009000000000000001); every digit is kept in "
    "the cache and in [summary.json](summary.json). The history tables (fig04, fig04b, fig05) end on a row at the "
    "impact instant, computed from the impact event's state.",
)


STIFFENED_TITLE = "Under the stiffened shaft model"


def stiffened_blocks(changes: Sequence[VerdictChange], run: Mapping[str, Any] | None = None) -> list[tuple]:
    """The section "Under the stiffened shaft model": the claims on both shaft models, side by side."""
    run = run or {}
    done = ""
    if "pieces_computed" in run:
        done = (f" ({run['pieces_computed']} piece(s) computed and {run['pieces_reused']} reused from the cache"
                + (f", {len(run['pieces_failed'])} failed: " + ", ".join(run["pieces_failed"])
                   if run.get("pieces_failed") else "") + ")")
    return [
        _h(2, STIFFENED_TITLE),
        _p("The figures and the claims above run the paper's linear shaft model. Here the same claims are scored, "
           "with the same grids and criteria, on the second-order stiffened shaft model "
           "(`SimulationOptions(shaft_model='stiffened')`, the package's default), whose shaft foreshortens as it "
           "bends: every piece the claims read is computed again with `Grid(shaft_model='stiffened')`" + done
           + "; nothing of that run is drawn. Its table is also in [stiffened/claims.csv](stiffened/claims.csv)."),
        _p(changes_sentence(changes)),
        *([_p(validity_sentence(run["validity_linear"], run["validity_stiffened"]))] if "validity_stiffened" in run
          else []),
        _table(["id", "the paper says", "linear verdict", "linear model gives", "stiffened verdict",
                "stiffened model gives", "changed"],
               [[c.id, c.paper, c.linear_verdict, c.linear_model, c.stiffened_verdict, c.stiffened_model or "-",
                 c.changed_text] for c in changes], verdict_col=(2, 4), fold=(6, (3, 5), "the numbers")),
    ]


def claim_evidence(c: Claim) -> str:
    """One line for the claims table: the claim's evidence, else (a claim not evaluated) its reason."""
    return c.evidence or c.reason or c.model.split("; ")[0] or "-"


def build_blocks(out_dir: Path, figs: Mapping[str, FigureData], claims: Sequence[Claim], grid: Grid,
                 run: Mapping[str, Any], files: Mapping[str, Sequence[str]],
                 stiffened: Sequence[VerdictChange] | None = None,
                 stiffened_run: Mapping[str, Any] | None = None, viewer: str | None = None) -> list[tuple]:
    counts = {v: sum(c.verdict == v for c in claims) for v in (HOLDS, PARTLY, NOT)}
    b: list[tuple] = [
        _h(1, "Reproduction of Suzuki & Inooka, \"Golf swing-robot adjusting to the characteristics of a golf club\""),
        _p(f"Generated by `flexswing reproduce` (flexswing {run['flexswing']}, "
           f"{'quick grids' if run['quick'] else 'full grids'}): {run['pieces_computed']} piece(s) computed and "
           f"{run['pieces_reused']} reused from the cache, {run['figures_drawn']} figure(s) drawn and "
           f"{run['figures_reused']} reused, {run['workers']} worker(s) on {run['cpu_count']} core(s), "
           f"{run['wall_s']:.1f} s wall time."),
        _p("Files beside this report: [report.md](report.md) (the same report as text), [summary.json](summary.json) "
           "(the headline numbers and every verdict, every digit); under each figure, its PNG, SVG and CSV data."),
        _p(f"Of the paper's {len(claims)} claims, {counts[HOLDS]} hold in the model, {counts[PARTLY]} hold partly "
           f"and {counts[NOT]} do not hold. Each row gives the verdict and the numbers that decide it; "
           "what the model gives in full, the criterion and the reason are under \"details\"."),
        _h(2, "Claims"),
        _table(["id", "the paper says", "verdict", "evidence", "the model gives", "criterion", "reason", "figure"],
               [[c.id, c.paper, c.verdict, claim_evidence(c), c.model, c.criterion, c.reason or "-", c.figure]
                for c in claims], verdict_col=2, fold=(3, (4, 5, 6), "details"), anchor_col=7),
        *(stiffened_blocks(stiffened, stiffened_run) if stiffened is not None else []),
        _h(2, "Energy budget"),
        _p(_energy_text(figs)),
        _table(["quantity", "base case", "posture-meeting swing"], _energy_rows(figs)),
        _h(2, "Figures"),
    ]
    for f in FIGURES:
        fd = figs[f.name]
        b.append(_h(3, f"{f.name}: {fd.title}"))
        b.append(_figure(f.name, fd.title, fd.caption, files[f.name]))
        if f.name == "fig04" and viewer is not None:
            b.append(_p(f"The base case's swing in the swing viewer: [{viewer}]({viewer}) (one page, no network: "
                        "the stick figure and the bent shaft with a time slider, the tip deflection and the head "
                        "speed against time, the delivery at impact)."))
        notes = f.notes(fd)
        if notes:
            b.append(_ul(notes))
    b.append(_h(2, "Choices made"))
    b.append(_ul(CHOICES))
    b.append(_h(2, "Criteria"))
    b.append(_table(["criterion", "threshold", "meaning", "name in the code"],
                    [[CRITERIA_TEXT[k].name, CRITERIA_TEXT[k].value_text(v), CRITERIA_TEXT[k].meaning, f"`{k}`"]
                     for k, v in CRITERIA.items()]))
    b.append(_h(2, "Grid"))
    b.append(_p("The grids and settings of this run (`flexswing.study.grid.Grid`, SI units: seconds, N m, "
                "N m^2, kg m^2, m/s); they are part of every cache key."))
    b.append(_table(["setting", "value"], [[f"`{k}`", str(v)] for k, v in grid.as_dict().items()]))
    return b


def build_report(out_dir: Path, figs: Mapping[str, FigureData], claims: Sequence[Claim], grid: Grid,
                 run: Mapping[str, Any], files: Mapping[str, Sequence[str]],
                 stiffened: Sequence[VerdictChange] | None = None,
                 stiffened_run: Mapping[str, Any] | None = None, viewer: str | None = None) -> tuple[str, str]:
    """The report as (markdown, html); the html embeds the PNGs found under ``out_dir``; ``viewer``, the
    base case's viewer page beside the report, is linked under Fig. 4.

    ``stiffened``, when given, adds the section "Under the stiffened shaft model" after the
    claims table (the claims on both shaft models; ``stiffened_run`` its piece counts).
    """
    blocks = build_blocks(out_dir, figs, claims, grid, run, files, stiffened, stiffened_run, viewer)
    return to_markdown(blocks), to_html(blocks, Path(out_dir), "flexswing: reproduction of Suzuki & Inooka")


def headline(figs: Mapping[str, FigureData], claims: Sequence[Claim]) -> dict[str, Any]:
    """The headline numbers for summary.json."""
    f4, f5 = figs["fig04"].meta["cases"], figs["fig05"].meta["cases"]
    out: dict[str, Any] = {
        "base_case": {**f4["base"]["swings"]["zero_crossing"], "energy": f4["base"]["energy"],
                      "hv_early_mps": f4["base"]["swings"]["early"]["head_speed_mps"],
                      "hv_late_mps": f4["base"]["swings"]["late"]["head_speed_mps"],
                      "best_fixed_release_s": f4["base"]["best_fixed_release_s"]},
        "posture_swing_tmax100": {**f4["posture"]["swings"]["zero_crossing"], "energy": f4["posture"]["energy"],
                                  "hv_early_mps": f4["posture"]["swings"]["early"]["head_speed_mps"],
                                  "hv_late_mps": f4["posture"]["swings"]["late"]["head_speed_mps"],
                                  "best_fixed_release_s": f4["posture"]["best_fixed_release_s"]},
        "rigid": {c: {"rigid_hv_mps": m["swings"]["rigid"]["head_speed_mps"],
                      "flexible_hv_mps": m["swings"]["flexible"]["head_speed_mps"],
                      "matching_tmax_nm": m["matching"]["tmax_nm"], "rigid_arm_leads": m["rigid_arm_leads"]}
                  for c, m in f5.items()},
        "fig07_fits": {ei: d["hv_vs_tmax_fit"] for ei, d in figs["fig07"].meta["per_ei"].items()},
        "fig07_peaks": {ei: [d["stretch_peak_hv_mps"], d["stretch_peak_tmax_nm"]]
                        for ei, d in figs["fig07"].meta["per_ei"].items()},
        "fig08_fits": {ic: d["hv_vs_tmax_fit"] for ic, d in figs["fig08"].meta["per_ic"].items()},
        "fig08_tmax_spread": figs["fig08"].meta["tmax_spread"],
        "fig09": figs["fig09"].meta["per_ei"],
        "fig10": {ic: {k: d.get(k) for k in ("posture_tu_s", "posture_hv_mps", "window_fit", "elasticity",
                                             "posture_curve_tu_line", "posture_curve_tu_change_rel")}
                  for ic, d in figs["fig10"].meta["per_ic"].items()},
        "fig11": figs["fig11"].meta["methods"],
        "fig12_plan": figs["fig12"].meta["plan"],
        "claims": {c.id: c.verdict for c in claims},
    }
    return out


__all__ = ["build_report", "headline", "to_markdown", "to_html", "inline_html", "claim_evidence"]
