"""report.md and a self-contained report.html (figures embedded as base64 PNG).

Both are rendered from one list of blocks (heading, paragraph, table, figure, list), so the
two say the same thing. Nothing here computes: the numbers and verdicts come from
:mod:`flexswing.study.analyses`.
"""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

from . import analyses as A

VERDICT_COLOUR = {A.HOLDS: "#d9f2d9", A.PARTLY: "#fff2cc", A.NOT: "#f8d7da"}


# --- blocks --------------------------------------------------------------------------------
def _h(level: int, text: str) -> tuple:
    return ("h", level, text)


def _p(text: str) -> tuple:
    return ("p", text)


def _ul(items: Sequence[str]) -> tuple:
    return ("ul", list(items))


def _table(header: Sequence[str], rows: Sequence[Sequence[str]], verdict_col: int | None = None) -> tuple:
    return ("table", list(header), [list(r) for r in rows], verdict_col)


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
figure { margin: 1.5em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
code { background: #f4f4f4; padding: 0 0.2em; }
"""


def to_html(blocks: Sequence[tuple], out_dir: Path, title: str) -> str:
    e = html.escape
    body: list[str] = []
    for b in blocks:
        kind = b[0]
        if kind == "h":
            body.append(f"<h{b[1]}>{e(b[2])}</h{b[1]}>")
        elif kind == "p":
            body.append(f"<p>{e(b[1])}</p>")
        elif kind == "ul":
            body.append("<ul>" + "".join(f"<li>{e(i)}</li>" for i in b[1]) + "</ul>")
        elif kind == "table":
            header, rows, vcol = b[1], b[2], b[3]
            t = ["<table><thead><tr>" + "".join(f"<th>{e(h)}</th>" for h in header) + "</tr></thead><tbody>"]
            for r in rows:
                cells = []
                for j, c in enumerate(r):
                    style = f' style="background:{VERDICT_COLOUR.get(c, "")}"' if j == vcol and c in VERDICT_COLOUR else ""
                    cells.append(f"<td{style}>{e(str(c))}</td>")
                t.append("<tr>" + "".join(cells) + "</tr>")
            t.append("</tbody></table>")
            body.append("".join(t))
        elif kind == "figure":
            _, name, ftitle, caption, files = b
            png = next(f for f in files if f.endswith(".png"))
            data = base64.b64encode((out_dir / png).read_bytes()).decode("ascii")
            others = ", ".join(e(f) for f in files if not f.endswith(".png"))
            body.append(f'<figure id="{e(name)}"><img alt="{e(ftitle)}" src="data:image/png;base64,{data}">'
                        f"<figcaption>{e(caption)} Data: {others}.</figcaption></figure>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{e(title)}</title><style>{_CSS}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


# --- content -------------------------------------------------------------------------------
def _num(x: Any, fmt: str = ".3g") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return format(x, fmt)


def _energy_rows(figs: Mapping[str, A.FigureData]) -> list[list[str]]:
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
    return [[lab, _num(cases["base"]["energy"][k], ".3g"), _num(cases["posture"]["energy"][k], ".3g")]
            for k, lab in labels]


def _energy_text(figs: Mapping[str, A.FigureData]) -> str:
    base = figs["fig04"].meta["cases"]["base"]
    mp = base["club"]["head_mass_kg"]
    lo, hi = A.PAPER_SPEED_RANGE_MPS
    e = base["energy"]
    return (f"Where the energy of the head comes from, for the base case (Tu 116 ms) and for the posture-meeting swing "
            f"at the same Tmax 100 N m. The paper's {lo:g}-{hi:g} m/s range needs a head energy of "
            f"{0.5 * mp * lo ** 2:.0f}-{0.5 * mp * hi ** 2:.0f} J ({mp:g} kg head) alone, while by the end of the "
            f"116 ms pulse the shoulder has done {e['shoulder_work_by_tu_j']:.0f} J and gravity gives "
            f"{e['gravity_energy_released_j']:.0f} J up to impact: the paper's speeds need a longer pulse (or more "
            f"torque) in this model.")


def _figure_notes(name: str, fd: A.FigureData) -> list[str]:
    m = fd.meta
    notes: list[str] = []
    if name == "fig04":
        for case, c in m["cases"].items():
            sw = c["swings"]
            notes.append(f"{case}: Tu {c['torque']['tu_s'] * 1e3:.1f} ms; release at the zero crossing "
                         f"{sw['zero_crossing']['release_time_s'] * 1e3:.1f} ms gives Hv {sw['zero_crossing']['head_speed_mps']:.2f} m/s "
                         f"(theta_im {_num(sw['zero_crossing']['theta_im_rad'], '.3f')} rad); 20 ms earlier "
                         f"{sw['early']['head_speed_mps']:.2f} m/s, 20 ms later {sw['late']['head_speed_mps']:.2f} m/s; "
                         f"best fixed release {c['best_fixed_release_s'] * 1e3:.0f} ms, {c['best_fixed_release_hv_mps']:.2f} m/s.")
    elif name == "fig04b":
        for case, c in m["cases"].items():
            notes.append(f"{case}: release {c['release_time_s'] * 1e3:.1f} ms, impact {c['impact_time_s'] * 1e3:.1f} ms; "
                         f"largest tip deflection {c['max_abs_tip_deflection_m'] * 1e3:.0f} mm "
                         f"({100 * c['max_abs_tip_deflection_m'] / c['shaft_length_m']:.0f} % of the shaft length, beyond "
                         f"the small deflections the linear beam model assumes); natural frequencies "
                         + ", ".join(f"{f:.2f}" for f in c["natural_frequencies_hz"]) + " Hz.")
    elif name == "fig05":
        for case, c in m["cases"].items():
            notes.append(f"{case}: rigid/flexible Hv {c['rigid_over_flexible']:.3f}; matching rigid Tmax "
                         f"{_num(c['matching']['tmax_nm'], '.1f')} N m ({c['matching']['direction']}); arm leads at impact "
                         f"(rigid swings): {c['rigid_arm_leads']}; flexible: {c['flexible_arm_leads']}.")
    elif name in ("fig07", "fig08"):
        per = m["per_ei"] if name == "fig07" else m["per_ic"]
        for k, d in per.items():
            fit = d["hv_vs_tmax_fit"]
            what = f"EI {k} N m^2" if name == "fig07" else f"Ic {k} kg m^2"
            notes.append(f"{what} (Ic {d['club']['ic_kgm2']:.4f} kg m^2, head {d['club']['head_mass_kg']:.4f} kg): "
                         + (f"Hv = {fit['slope']:.4f} Tmax + {fit['intercept']:.3f}, R^2 {fit['r_squared']:.4f} on "
                            f"{fit['n_points']} points; " if fit else "no fit; ")
                         + f"first rising stretch peaks at {d['stretch_peak_hv_mps']:.2f} m/s (Tmax "
                           f"{d['stretch_peak_tmax_nm']:.0f} N m); reachable {d['reachable_speed_mps'][0]:.2f}-"
                           f"{d['reachable_speed_mps'][1]:.2f} m/s.")
    elif name == "fig09":
        for k, d in m["per_ei"].items():
            if "posture_tu_s" in d:
                notes.append(f"EI {k} N m^2: theta_im = 3 pi/2 at Tu {d['posture_tu_s'] * 1e3:.1f} ms, slope "
                             f"{d['slope_rad_per_s'] * 1e-3:.4f} rad/ms; theta_im at 116 ms: "
                             f"{d['theta_im_at_paper_tu_rad']:.3f} rad; theta1 = theta2 reached in "
                             f"{100 * d['reached_fraction']:.0f} % of the sweep.")
    elif name == "fig10":
        for k, d in m["per_ic"].items():
            f = d.get("window_fit")
            if f:
                notes.append(f"Ic {k} kg m^2: posture at Tu {d['posture_tu_s'] * 1e3:.1f} ms (Hv {d['posture_hv_mps']:.2f} m/s); "
                             f"within +-30 ms Hv = {f['slope'] * 1e-3:.4f} m/s per ms x Tu + ..., R^2 {f['r_squared']:.4f}, "
                             f"elasticity {d['elasticity']:.2f}; over the full sweep R^2 "
                             f"{_num(d['full_range_fit']['r_squared'], '.3f')}.")
    elif name == "fig11":
        for meth, d in m["methods"].items():
            notes.append(f"{meth}: max |e_hv| {_num(d['max_abs_e_hv_percent'], '.3f')} %, {d['n_ok']}/{d['n']} ok, "
                         f"{d['n_posture_not_met']} posture_not_met, {d['n_planning_error']} planning errors.")
    elif name == "fig12":
        pl = m["plan"]
        notes.append(f"Tmax {pl['tmax_nm']:.2f} N m, Tu {pl['tu_s'] * 1e3:.2f} ms, Hv {pl['head_speed_mps']:.3f} m/s, "
                     f"theta_im error {pl['theta_im_error_rad']:+.2e} rad, release {pl['release_time_s'] * 1e3:.1f} ms, "
                     f"impact {pl['impact_time_s'] * 1e3:.1f} ms (club Ic {m['club']['ic_kgm2']:.4f} kg m^2).")
    return notes


CHOICES = (
    "Base case = flexswing.simulate() defaults: the lightest club by masses (0.075 kg shaft, 0.20 kg head, EI 80 N m^2), "
    "which has Ic = 0.2352 kg m^2 about the shaft root by the package's definition (the paper quotes 0.227); Tmax "
    "100 N m, Tu 116 ms, Te 50 ms; RK4 at 1 ms, two modes, shaft statically bent at the start; release at the first "
    "negative-to-positive zero crossing of the tip deflection.",
    "Posture-meeting counterpart: the same club and Tmax with the Tu that meets theta_im = 3 pi/2, taken from "
    "flexswing.calibrate on a one-point Tmax grid (the smallest Tu on the rising branch, as in the calibration curve).",
    "Rigid shaft: SimulationOptions(n_modes=0), released at the flexible swing's release time (ReleaseAtTime); the "
    "matching Tmax (same Tu, Te and release time) by a scan of Tmax and Brent's method, starting from 100 N m in the "
    "direction that closes the gap.",
    "Figs. 7, 9: Club(shaft_ei_nm2=EI), light club masses. Figs. 8, 10: Club.from_moment_of_inertia(Ic, "
    "shaft_mass_kg=0.075, shaft_ei_nm2=70), solid-sphere head. Fig. 11, 12: Club(shaft_ei_nm2=100).",
    "Tu sweeps run from 50 ms (Tu cannot be shorter than the 50 ms plateau) to 600 ms; NaN where theta1 = theta2 "
    "was not reached.",
    "Fitted lines (Figs. 7, 8) use the planner's fit points: the first stretch of the posture curve where Hv rises "
    "with Tmax, Hv within 32-43 m/s. Fig. 10 (a) fits Hv(Tu) at Tmax 100 N m within +-30 ms of the Tu that meets "
    "the posture condition; (b) shows the planner's Tu(Hv) line.",
    "Verdicts are computed from the data by the criteria in the table below; where a claim concerns the base case and "
    "the posture-meeting swing, both are scored and combined (both hold: holds; neither: does not hold; else partly).",
)


def build_blocks(out_dir: Path, figs: Mapping[str, A.FigureData], claims: Sequence[A.Claim], grid: A.Grid,
                 run: Mapping[str, Any], files: Mapping[str, Sequence[str]]) -> list[tuple]:
    counts = {v: sum(c.verdict == v for c in claims) for v in (A.HOLDS, A.PARTLY, A.NOT)}
    b: list[tuple] = [
        _h(1, "Reproduction of Suzuki & Inooka, \"Golf swing-robot adjusting to the characteristics of a golf club\""),
        _p(f"Generated by `flexswing reproduce` (flexswing {run['flexswing']}, "
           f"{'quick grids' if run['quick'] else 'full grids'}): {run['pieces_computed']} piece(s) computed and "
           f"{run['pieces_reused']} reused from the cache, {run['figures_drawn']} figure(s) drawn and "
           f"{run['figures_reused']} reused, {run['workers']} worker(s) on {run['cpu_count']} core(s), "
           f"{run['wall_s']:.1f} s wall time."),
        _p(f"Of the paper's {len(claims)} claims, {counts[A.HOLDS]} hold in the model, {counts[A.PARTLY]} hold partly "
           f"and {counts[A.NOT]} do not hold."),
        _h(2, "Claims"),
        _table(["id", "the paper says", "the model gives", "verdict", "criterion", "reason", "figure"],
               [[c.id, c.paper, c.model, c.verdict, c.criterion, c.reason or "-", c.figure] for c in claims],
               verdict_col=3),
        _h(2, "Energy budget"),
        _p(_energy_text(figs)),
        _table(["quantity", "base case", "posture-meeting swing"], _energy_rows(figs)),
        _h(2, "Figures"),
    ]
    for f in A.FIGURES:
        fd = figs[f.name]
        b.append(_h(3, f"{f.name}: {fd.title}"))
        b.append(_figure(f.name, fd.title, fd.caption, files[f.name]))
        notes = _figure_notes(f.name, fd)
        if notes:
            b.append(_ul(notes))
    b.append(_h(2, "Choices made"))
    b.append(_ul(CHOICES))
    b.append(_h(2, "Criteria"))
    b.append(_table(["criterion", "value"], [[k, f"{v:g}"] for k, v in A.CRITERIA.items()]))
    b.append(_h(2, "Grid"))
    b.append(_table(["setting", "value"], [[k, str(v)] for k, v in grid.as_dict().items()]))
    return b


def build_report(out_dir: Path, figs: Mapping[str, A.FigureData], claims: Sequence[A.Claim], grid: A.Grid,
                 run: Mapping[str, Any], files: Mapping[str, Sequence[str]]) -> tuple[str, str]:
    """The report as (markdown, html); the html embeds the PNGs found under ``out_dir``."""
    blocks = build_blocks(out_dir, figs, claims, grid, run, files)
    return to_markdown(blocks), to_html(blocks, Path(out_dir), "flexswing: reproduction of Suzuki & Inooka")


__all__ = ["build_report", "to_markdown", "to_html"]
