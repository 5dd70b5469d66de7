"""Validate the linear and stiffened shaft models against the geometrically exact engine.

Swings each case on the three shaft models (the modal ones with flexswing's defaults: 2
modes, RK4 at 1 ms; the exact one with flexswing.simulator.exact's converged defaults: 16 ANCF
elements, 50 us), plans the torque for 33, 36, 39 and 42 m/s on two clubs with each model,
and writes the numbers (validation.json, validation.csv), the tables of
docs/validation.md (tables.md) and the figures (PNG) to the output folder:

    PYTHONPATH=src python scripts/validation.py [--out docs/figures/validation] [--plot-only]

``--plot-only`` redraws the figures and tables from an existing validation.json. Needs
the ``exact`` extra (Exudyn) and matplotlib. Some 4-5 minutes on one core.

Cases (all at release on the tip's zero crossing, static start shape):

- ``base``: the paper's base case (fs.simulate's defaults: EI 80, Tmax 100 N m, Tu 116 ms, Te 50 ms);
- ``pulse``: the base club and the base trapezoid at Tmax 40 to 150 N m (short, violent pulses);
- ``stiffness``: the base torque on stiffer shafts, EI 320 to 5120 N m^2 (small deflection);
- ``slow``: EI 80, Tmax 20 N m, Tu 300 ms (small deflection, but tension, T L3^2/EI ~ 0.7);
- ``planned``: the stiffened model's plan for each target speed on the EI 100 light club and
  the EI 80 base club, swung on the three models.

Each modal swing's largest tip deflection and slope are the result's own (``max_tip_deflection_m``,
``max_tip_slope_rad``: up to impact), the figures its validity warnings are judged by.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import flexswing as fs
from flexswing.simulator import exact
from flexswing.common.numerics import finite_or_none
from flexswing.planning.planner import POSTURE_ANGLE_RAD, correct_on_exact_engine
from flexswing.core.specs import ShaftModel
from flexswing.core.validity import VALID_RANGES

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = ROOT / "docs" / "figures" / "validation"

# Targets (the issue): a model holds on a swing when all three are met against the exact engine.
TARGET_HV = 2e-3              # |Hv / Hv_exact - 1|
TARGET_THETA_RAD = 3e-3       # |theta_im - theta_im_exact|
TARGET_RELEASE_S = 0.5e-3     # |release - release_exact|
TARGET_PLAN_TMAX = 5e-3       # |Tmax / Tmax_exact - 1|
TARGET_PLAN_TU_S = 1e-3       # |Tu - Tu_exact|
# The plan "solved on the exact engine": corrected from the stiffened plan to these.
SOLVED_SPEED_TOLERANCE = 1e-4
SOLVED_THETA_TOLERANCE_RAD = 1e-4
ENGINE_SPEED_TOLERANCE = 1e-3   # flexswing.plan(shaft_model="exact")'s
ENGINE_THETA_TOLERANCE_RAD = 1e-3

MODELS = ("linear", "stiffened", "exact")
CLUBS = {"EI 100 light club": fs.Club(shaft_ei_nm2=100.0), "EI 80 base club": fs.Club()}
SPEEDS = (33.0, 36.0, 39.0, 42.0)
PULSE_TMAX = (40.0, 60.0, 80.0, 120.0, 150.0)
STIFFNESS_EI = (320.0, 640.0, 1280.0, 5120.0)
HISTORY_CASES = ("base", "planned EI 80 base club 42 m/s")
COLOURS = {"linear": "#1f77b4", "stiffened": "#d62728", "exact": "#222222"}


def modal_options(model: str, club: fs.Club | None = None) -> fs.SimulationOptions:
    """flexswing's defaults (2 modes, RK4 at 1 ms); 0.1 ms where 1 ms is beyond RK4's limit (stiff shafts)."""
    stable = fs.largest_stable_step(club=club, shaft_model=model)
    return fs.SimulationOptions(shaft_model=model, dt_s=1e-3 if stable >= 1e-3 else 1e-4)


def swing_row(case: str, group: str, club: fs.Club, torque: fs.TrapezoidTorque, model: str,
              keep_history: bool = False) -> dict:
    """One swing on one model, as a flat record (times in ms, deflection in m and per shaft length)."""
    t0 = time.perf_counter()
    hist = None
    if model == "exact":
        r = exact.simulate_exact(club, torque)
        status, hv, theta, rel, imp = r.status, r.head_speed_mps, r.theta_im_rad, r.release_time_s, r.impact_time_s
        defl, slope = r.max_tip_deflection_m, r.max_tip_slope_rad
        if keep_history:
            h = r.histories
            hist = {"time_s": h["time_s"][::5].tolist(), "tip_deflection_m": h["tip_deflection_m"][::5].tolist()}
    else:
        res = fs.simulate(club, torque, options=modal_options(model, club))
        status, hv, theta = res.status.value, res.head_speed_mps, res.theta_im_rad
        rel, imp = res.release_time_s, res.impact_time_s
        defl, slope = res.max_tip_deflection_m, res.max_tip_slope_rad
        if keep_history:
            hist = {"time_s": res.history("time_s").tolist(), "tip_deflection_m": res.history("tip_deflection_m").tolist()}
    row = {
        "case": case, "group": group, "model": model, "shaft_ei_nm2": club.shaft_ei_nm2,
        "tmax_nm": torque.tmax_nm, "tu_ms": 1e3 * torque.tu_s, "te_ms": 1e3 * torque.te_s,
        "dt_ms": 1e3 * (exact.DEFAULT_DT_S if model == "exact" else res.options.dt_s),
        "status": status, "release_ms": 1e3 * rel, "impact_ms": 1e3 * imp, "head_speed_mps": hv,
        "theta_im_rad": theta, "max_tip_deflection_m": defl,
        "max_tip_deflection_fraction": defl / club.shaft_length_m, "max_tip_slope_rad": slope,
        "wall_s": time.perf_counter() - t0,
    }
    if hist is not None:
        row["history"] = hist
    return row


def case_rows(case: str, group: str, club: fs.Club, torque: fs.TrapezoidTorque) -> list[dict]:
    rows = [swing_row(case, group, club, torque, m, keep_history=case in HISTORY_CASES) for m in MODELS]
    print(f"  {case}: " + ", ".join(f"{r['model']} Hv {r['head_speed_mps']:.3f}" for r in rows), flush=True)
    return rows


def plan_record(club_name: str, club: fs.Club, speed: float) -> tuple[dict, fs.TrapezoidTorque]:
    """The linear, stiffened and exact-solved plans for one target, and each modal plan's exact swing."""
    linear = fs.plan(club, speed, options=modal_options("linear"))
    stiffened = fs.plan(club, speed)
    t0 = time.perf_counter()
    solved = correct_on_exact_engine(stiffened, speed_tolerance=SOLVED_SPEED_TOLERANCE,
                                     theta_tolerance_rad=SOLVED_THETA_TOLERANCE_RAD)
    wall = time.perf_counter() - t0
    # Exact swings flexswing.plan(shaft_model="exact") takes (the same iteration, stopped at its tolerances).
    engine_swings = next((k + 1 for k, c in enumerate(solved.corrections)
                          if abs(c[2] / speed - 1) <= ENGINE_SPEED_TOLERANCE
                          and abs(c[3] - POSTURE_ANGLE_RAD) <= ENGINE_THETA_TOLERANCE_RAD), None)
    lin_on_exact = exact.simulate_exact(club, linear.torque)
    first = solved.corrections[0]    # the exact swing of the stiffened plan
    rec = {
        "club": club_name, "shaft_ei_nm2": club.shaft_ei_nm2, "commanded_speed_mps": speed,
        "linear": {"tmax_nm": linear.tmax_nm, "tu_ms": 1e3 * linear.tu_s,
                   "exact_head_speed_mps": lin_on_exact.head_speed_mps, "exact_theta_im_rad": lin_on_exact.theta_im_rad},
        "stiffened": {"tmax_nm": stiffened.tmax_nm, "tu_ms": 1e3 * stiffened.tu_s,
                      "exact_head_speed_mps": first[2], "exact_theta_im_rad": first[3]},
        "exact": {"tmax_nm": solved.tmax_nm, "tu_ms": 1e3 * solved.tu_s, "head_speed_mps": solved.head_speed_mps,
                  "theta_im_rad": solved.theta_im_rad, "exact_swings_solved": solved.exact_swings,
                  "exact_swings_engine_tolerance": engine_swings, "wall_s": wall,
                  "corrections": [list(c) for c in solved.corrections]},
    }
    print(f"  plans {club_name} {speed:g} m/s: linear {linear.tmax_nm:.2f}/{1e3 * linear.tu_s:.2f}, stiffened "
          f"{stiffened.tmax_nm:.2f}/{1e3 * stiffened.tu_s:.2f}, exact {solved.tmax_nm:.2f}/{1e3 * solved.tu_s:.2f} "
          f"({solved.exact_swings} exact swings)", flush=True)
    return rec, stiffened.torque


def convergence_check(club: fs.Club, torque: fs.TrapezoidTorque, label: str) -> dict:
    """The exact engine's defaults against 32 elements at 25 us on the largest-deflection case."""
    out = {"case": label}
    for name, kw in (("default (16 elements, 50 us)", {}), ("reference (32 elements, 25 us)",
                                                           {"n_elements": 32, "dt_s": 2.5e-5})):
        r = exact.simulate_exact(club, torque, **kw)
        out[name] = {"release_ms": 1e3 * r.release_time_s, "impact_ms": 1e3 * r.impact_time_s,
                     "head_speed_mps": r.head_speed_mps, "theta_im_rad": r.theta_im_rad,
                     "max_tip_deflection_m": r.max_tip_deflection_m, "max_tip_slope_rad": r.max_tip_slope_rad,
                     "energy_drift_j": r.energy_drift_j, "work_j": float(r.histories["work_j"][-1]),
                     "wall_s": r.wall_time_s}
    print(f"  convergence on {label}: " + json.dumps(out), flush=True)
    return out


def divergence_demo() -> dict:
    """The README's two-step torque (120 N m for 80 ms, then 60 N m to 200 ms, release at 150 ms)."""
    torque = fs.TorqueProfile.two_step(120.0, 60.0, switch_s=0.08, end_s=0.2)
    release = fs.ReleaseAtTime(0.15)
    out = {"torque": "two_step(120, 60, switch 80 ms, end 200 ms), release at 150 ms"}
    for model in ("linear", "stiffened"):
        r = fs.simulate(torque=torque, release=release, options=modal_options(model))
        out[model] = {"status": r.status.value, "message": r.message, "head_speed_mps": r.head_speed_mps,
                      "max_tip_deflection_m": r.max_tip_deflection_m}
    print("  two-step: " + json.dumps(out), flush=True)
    return out


# --- analysis ----------------------------------------------------------------------------

def compare(rows: list[dict]) -> list[dict]:
    """Each modal swing against the exact swing of the same case: the differences and the verdict."""
    by_case: dict[str, dict[str, dict]] = {}
    for r in rows:
        by_case.setdefault(r["case"], {})[r["model"]] = r
    out = []
    for case, models in by_case.items():
        ex = models["exact"]
        for model in ("linear", "stiffened"):
            m = models[model]
            d_hv = m["head_speed_mps"] / ex["head_speed_mps"] - 1.0
            d_theta = m["theta_im_rad"] - ex["theta_im_rad"]
            d_rel = m["release_ms"] - ex["release_ms"]
            ok = all(math.isfinite(v) for v in (d_hv, d_theta, d_rel)) and (
                abs(d_hv) <= TARGET_HV and abs(d_theta) <= TARGET_THETA_RAD and abs(d_rel) <= 1e3 * TARGET_RELEASE_S)
            out.append({"case": case, "group": m["group"], "model": model, "d_hv": d_hv, "d_theta_rad": d_theta,
                        "d_release_ms": d_rel, "d_impact_ms": m["impact_ms"] - ex["impact_ms"],
                        "max_tip_deflection_fraction": m["max_tip_deflection_fraction"],
                        "max_tip_slope_rad": m["max_tip_slope_rad"],
                        "exact_max_tip_deflection_fraction": ex["max_tip_deflection_fraction"], "meets_targets": ok})
    return out


def thresholds(comparisons: list[dict], model: str) -> dict:
    """The largest tip deflection and slope (the model's own) below which every swing met the targets."""
    rows = [c for c in comparisons if c["model"] == model]
    out = {}
    for key in ("max_tip_deflection_fraction", "max_tip_slope_rad"):
        failing = [c[key] for c in rows if not c["meets_targets"]]
        first_fail = min(failing) if failing else math.inf
        passing = [c[key] for c in rows if c["meets_targets"] and c[key] < first_fail]
        out[key] = max(passing) if passing else 0.0
        out[key.replace("max_", "first_failing_")] = first_fail
        out[key.replace("max_", "threshold_")] = round_up_below(out[key], first_fail)
    return out


def round_up_below(value: float, limit: float) -> float:
    """value rounded up to two significant figures, or to more where two would reach the limit."""
    for digits in (2, 3, 4):
        e = math.floor(math.log10(value)) - digits + 1 if value > 0 else 0
        up = math.ceil(value / 10.0**e - 1e-9) * 10.0**e
        if up < limit:
            return float(f"{up:.{digits}g}")
    return value


# --- output ------------------------------------------------------------------------------

def fmt(x, spec, scale=1.0):
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(scale * x, spec)


def tables(data: dict) -> str:
    rows, comps, plans = data["swings"], data["comparisons"], data["plans"]
    by = {(c["case"], c["model"]): c for c in comps}
    lines = ["### Swings on the three models", "",
             "d = model - exact; Hv difference relative; `ok` = all three targets met (Hv 0.2 %, theta_im 3e-3 rad, "
             "release 0.5 ms). Deflection and slope are each model's own largest values up to impact.", "",
             "| case | model | Tmax [N m] | Tu [ms] | release [ms] | impact [ms] | Hv [m/s] | theta_im [rad] "
             "| max tip defl. [m] (of L3) | max tip slope [rad] | d Hv [%] | d theta_im [rad] | d release [ms] | targets |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    last = None
    for r in rows:
        c = by.get((r["case"], r["model"]))
        first = r["case"] != last
        last = r["case"]
        lines.append(
            f"| {r['case'] if first else ''} | {r['model']} | {r['tmax_nm']:.2f} | {r['tu_ms']:.2f} | "
            f"{fmt(r['release_ms'], '.3f')} | {fmt(r['impact_ms'], '.3f')} | {fmt(r['head_speed_mps'], '.3f')} | "
            f"{fmt(r['theta_im_rad'], '.4f')} | {r['max_tip_deflection_m']:.3f} ({100 * r['max_tip_deflection_fraction']:.1f} %) | "
            f"{r['max_tip_slope_rad']:.3f} | "
            + (f"{fmt(c['d_hv'], '+.3f', 100.0)} | {fmt(c['d_theta_rad'], '+.1e')} | {fmt(c['d_release_ms'], '+.3f')} | "
               f"{'ok' if c['meets_targets'] else '**no**'} |" if c else "| | | |"))
    lines += ["", "### Plans for the same targets", "",
              "Tmax [N m] / Tu [ms] of each model's plan; `exact` is solved on the exact engine (from the stiffened "
              "plan, to 0.01 % and 1e-4 rad). d = modal plan - exact plan. `on exact` is the Hv and theta_im error "
              "the modal plan's torque gives on the exact engine.", "",
              "| club | Hvs [m/s] | linear plan | stiffened plan | exact plan | linear d Tmax [%] / d Tu [ms] "
              "| stiffened d Tmax [%] / d Tu [ms] | linear plan on exact: e_hv [%] / d theta [rad] "
              "| stiffened plan on exact: e_hv [%] / d theta [rad] | exact swings (0.1 %, 1e-3 / 0.01 %, 1e-4) |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for p in plans:
        v = p["commanded_speed_mps"]
        lin, st, ex = p["linear"], p["stiffened"], p["exact"]

        def d(m):
            return f"{100 * (m['tmax_nm'] / ex['tmax_nm'] - 1):+.2f} / {m['tu_ms'] - ex['tu_ms']:+.2f}"

        def on(m):
            return f"{100 * (m['exact_head_speed_mps'] / v - 1):+.3f} / {m['exact_theta_im_rad'] - POSTURE_ANGLE_RAD:+.1e}"
        lines.append(f"| {p['club']} | {v:g} | {lin['tmax_nm']:.2f} / {lin['tu_ms']:.2f} | {st['tmax_nm']:.2f} / "
                     f"{st['tu_ms']:.2f} | {ex['tmax_nm']:.2f} / {ex['tu_ms']:.2f} | {d(lin)} | {d(st)} | {on(lin)} | "
                     f"{on(st)} | {ex['exact_swings_engine_tolerance']} / {ex['exact_swings_solved']} |")
    lines += ["", "### Thresholds", "",
              "| model | largest tip deflection (of L3) with every swing at or below it within the targets | first failing "
              "| threshold | largest tip slope [rad] likewise | first failing | threshold | flexswing.core.validity |",
              "|---|---|---|---|---|---|---|---|"]
    for model, t in data["thresholds"].items():
        rng = VALID_RANGES[ShaftModel(model)]
        same = (rng.max_tip_deflection_fraction, rng.max_tip_slope_rad) == (
            t["threshold_tip_deflection_fraction"], t["threshold_tip_slope_rad"])
        lines.append(f"| {model} | {100 * t['max_tip_deflection_fraction']:.2f} % | "
                     f"{100 * t['first_failing_tip_deflection_fraction']:.2f} % | "
                     f"{100 * t['threshold_tip_deflection_fraction']:.3g} % | {t['max_tip_slope_rad']:.4f} | "
                     f"{t['first_failing_tip_slope_rad']:.4f} | {t['threshold_tip_slope_rad']:.3g} | "
                     f"{'the same' if same else f'differs: {rng.max_tip_deflection_fraction:g}, {rng.max_tip_slope_rad:g}'} |")
    return "\n".join(lines) + "\n"


def write_csv(path: Path, rows: list[dict]) -> None:
    keys = [k for k in rows[0] if k != "history"]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.9g}" if isinstance(v, float) else ("" if v is None else v))
                        for k, v in r.items() if k in keys})


def figures(data: dict, out: Path) -> list[Path]:
    from flexswing.plot import new_figure

    written = []

    def save(fig, name):
        path = out / f"{name}.png"
        fig.savefig(path, metadata={"Software": None})
        written.append(path)

    # 1-2. Tip deflection histories of the base case and of the most violent planned swing.
    for case, name in ((HISTORY_CASES[0], "tip_deflection_base"), (HISTORY_CASES[1], "tip_deflection_planned")):
        fig = new_figure(7.5, 4.2)
        ax = fig.add_subplot()
        rows = [r for r in data["swings"] if r["case"] == case]
        for r in rows:
            h = r["history"]
            t = np.array(h["time_s"]) * 1e3
            keep = t <= r["impact_ms"] + 1e-9
            ax.plot(t[keep], np.array(h["tip_deflection_m"])[keep], color=COLOURS[r["model"]],
                    lw=1.2 if r["model"] == "exact" else 1.6, ls="-" if r["model"] != "linear" else "--",
                    label=f"{r['model']}: release {r['release_ms']:.1f} ms, Hv {r['head_speed_mps']:.2f} m/s")
            ax.axvline(r["release_ms"], color=COLOURS[r["model"]], lw=0.8, ls=":")
        ax.axhline(0.0, color="0.6", lw=0.6)
        r0 = rows[0]
        ax.set_title(f"{case}: EI {r0['shaft_ei_nm2']:g} N m$^2$, Tmax {r0['tmax_nm']:.1f} N m, "
                     f"Tu {r0['tu_ms']:.1f} ms (dotted: release)", fontsize=9.5)
        ax.set_xlabel("time t [ms] (to impact)")
        ax.set_ylabel("tip deflection y(L3) [m] (grip frame)")
        ax.legend(fontsize=8, loc="best")
        ax.grid(alpha=0.3)
        save(fig, name)

    # 3. Differences from the exact engine against each model's largest tip deflection.
    comps = data["comparisons"]
    fig = new_figure(11.0, 3.9)
    panels = (("d_hv", 100.0, 100 * TARGET_HV, "|Hv - Hv_exact| / Hv_exact [%]"),
              ("d_theta_rad", 1.0, TARGET_THETA_RAD, "|theta_im - theta_im_exact| [rad]"),
              ("d_release_ms", 1.0, 1e3 * TARGET_RELEASE_S, "|release - release_exact| [ms]"))
    markers = {"base": "*", "pulse": "s", "stiffness": "^", "slow": "v", "planned": "o"}
    for k, (key, scale, target, label) in enumerate(panels):
        ax = fig.add_subplot(1, 3, k + 1)
        for model in ("linear", "stiffened"):
            for group, mk in markers.items():
                pts = [c for c in comps if c["model"] == model and c["group"] == group and c[key] is not None]
                if not pts:
                    continue
                x = [100 * c["max_tip_deflection_fraction"] for c in pts]
                y = [max(abs(scale * c[key]), 1e-6) for c in pts]
                ax.plot(x, y, mk, color=COLOURS[model], ms=7 if mk == "*" else 5, mfc="none" if model == "linear" else
                        COLOURS[model], label=f"{model}, {group}" if k == 0 else None, ls="none")
        ax.axhline(target, color="0.3", ls="--", lw=1.0, label="target" if k == 0 else None)
        ax.set_yscale("log")
        ax.set_xlabel("model's largest tip deflection [% of L3]")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, which="both")
        for model, t in data["thresholds"].items():
            if model in ("linear", "stiffened"):
                ax.axvline(100 * t["max_tip_deflection_fraction"], color=COLOURS[model], lw=0.8, ls=":")
    fig.legend(loc="outside right center", fontsize=7.5)
    fig.suptitle("Modal models against the exact engine (dashed: target; dotted: each model's threshold)", fontsize=10)
    save(fig, "errors_vs_deflection")

    # 4. Plans: Tmax and Tu of each model against the commanded speed, and the differences.
    fig = new_figure(10.0, 6.5)
    axes = [fig.add_subplot(2, 2, i + 1) for i in range(4)]
    styles = {"EI 100 light club": "-", "EI 80 base club": "--"}
    for club, ls in styles.items():
        ps = [p for p in data["plans"] if p["club"] == club]
        v = [p["commanded_speed_mps"] for p in ps]
        for model in MODELS:   # the exact plan thin, with open markers, over the stiffened one it nearly covers
            style = dict(marker="o", ms=7, mfc="none", lw=0.9) if model == "exact" else dict(marker="o", ms=3.5, lw=1.6)
            axes[0].plot(v, [p[model]["tmax_nm"] for p in ps], ls, color=COLOURS[model], label=f"{model}, {club}",
                         zorder=3 if model == "exact" else 2, **style)
            axes[1].plot(v, [p[model]["tu_ms"] for p in ps], ls, color=COLOURS[model],
                         zorder=3 if model == "exact" else 2, **style)
        for model in ("linear", "stiffened"):
            axes[2].plot(v, [100 * (p[model]["tmax_nm"] / p["exact"]["tmax_nm"] - 1) for p in ps], ls, marker="o",
                         ms=3.5, color=COLOURS[model])
            axes[3].plot(v, [p[model]["tu_ms"] - p["exact"]["tu_ms"] for p in ps], ls, marker="o", ms=3.5,
                         color=COLOURS[model])
    for ax, tgt in ((axes[2], 100 * TARGET_PLAN_TMAX), (axes[3], 1e3 * TARGET_PLAN_TU_S)):
        ax.axhspan(-tgt, tgt, color="0.85", zorder=0, label="target")
        ax.axhline(0.0, color="0.5", lw=0.6)
    labels = ("plan's Tmax [N m]", "plan's Tu [ms]", "Tmax - Tmax(exact plan) [% of it]", "Tu - Tu(exact plan) [ms]")
    for ax, lab in zip(axes, labels):
        ax.set_xlabel("commanded head speed Hvs [m/s]")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, handlelength=4.0)  # long enough to show the EI 80 lines dashed
    axes[2].legend(fontsize=7, loc="lower left")
    fig.suptitle("Plans (Tmax, Tu; Te 50 ms) for the same targets on each model (grey band: target)", fontsize=10)
    save(fig, "plans")
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--plot-only", action="store_true", help="redraw from an existing validation.json")
    args = ap.parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    if args.plot_only:
        data = json.loads((out / "validation.json").read_text())
    else:
        rows, plans = [], []
        print("swings:", flush=True)
        rows += case_rows("base", "base", fs.Club(), fs.TrapezoidTorque())
        for tmax in PULSE_TMAX:
            rows += case_rows(f"pulse Tmax {tmax:g}", "pulse", fs.Club(), fs.TrapezoidTorque(tmax_nm=tmax))
        for ei in STIFFNESS_EI:
            rows += case_rows(f"stiffness EI {ei:g}", "stiffness", fs.Club(shaft_ei_nm2=ei), fs.TrapezoidTorque())
        rows += case_rows("slow", "slow", fs.Club(), fs.TrapezoidTorque(tmax_nm=20.0, tu_s=0.3))
        print("plans:", flush=True)
        for name, club in CLUBS.items():
            for v in SPEEDS:
                rec, torque = plan_record(name, club, v)
                plans.append(rec)
                rows += case_rows(f"planned {name} {v:g} m/s", "planned", club, torque)
        largest = max((r for r in rows if r["model"] == "exact"), key=lambda r: r["max_tip_deflection_m"])
        club = fs.Club(shaft_ei_nm2=largest["shaft_ei_nm2"])
        conv = convergence_check(club, fs.TrapezoidTorque(largest["tmax_nm"], largest["tu_ms"] * 1e-3,
                                                          largest["te_ms"] * 1e-3), largest["case"])
        data = {"swings": rows, "plans": plans, "convergence": conv, "two_step": divergence_demo(),
                "targets": {"hv": TARGET_HV, "theta_im_rad": TARGET_THETA_RAD, "release_s": TARGET_RELEASE_S,
                            "plan_tmax": TARGET_PLAN_TMAX, "plan_tu_s": TARGET_PLAN_TU_S}}
        data["comparisons"] = compare(rows)
        data["thresholds"] = {m: thresholds(data["comparisons"], m) for m in ("linear", "stiffened")}
        data["run_time_s"] = time.perf_counter() - t0
        data = finite_or_none(data)
        (out / "validation.json").write_text(json.dumps(data, indent=1, allow_nan=False))
        write_csv(out / "validation.csv", rows)
    data["thresholds"] = {m: thresholds(data["comparisons"], m) for m in ("linear", "stiffened")}
    (out / "tables.md").write_text(tables(data))
    for p in figures(data, out):
        print("wrote", p.relative_to(ROOT) if p.is_relative_to(ROOT) else p)
    print(f"thresholds: {json.dumps(data['thresholds'])}")
    print(f"run time {time.perf_counter() - t0:.1f} s (computation {data.get('run_time_s', float('nan')):.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
