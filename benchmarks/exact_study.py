"""The evidence behind docs/exact-engine.md: convergence, energy balance, modal comparison, cost.

    python benchmarks/exact_study.py [--quick] [--json PATH]

prints markdown tables: for the base case and a fast (~38 m/s) case, the release and
impact times, Hv and theta_im against the number of ANCF elements, the step and the axial
stiffness; the energy balance; the exact engine beside the linear modal model
(flexswing.simulate) on small-deflection swings and on the two cases; the wall time of
one default exact swing. Needs the [exact] extra. Some 3 minutes on two cores.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import flexswing
from flexswing import Club, SimulationOptions, TrapezoidTorque
from flexswing.simulator.exact import DEFAULT_DT_S, DEFAULT_N_ELEMENTS, default_axial_stiffness_n, simulate_exact

CASES = {
    "base": (Club(), TrapezoidTorque()),
    "fast": (Club(shaft_ei_nm2=100.0), TrapezoidTorque(tmax_nm=81.90, tu_s=0.33022)),
}
# docs/choices.md: with Tmax 100 N m the modal model meets the posture condition at Tu 324.7 ms, 40.5 m/s
FAST_EI80 = {"40 m/s on EI 80 (Tmax 100, Tu 324.7 ms)": (Club(), TrapezoidTorque(tmax_nm=100.0, tu_s=0.3247))}
SMALL = {
    "stiff (EI 1e4)": (Club(shaft_ei_nm2=1.0e4), TrapezoidTorque()),
    "stiff (EI 1e4), fast torque": (Club(shaft_ei_nm2=1.0e4), TrapezoidTorque(tmax_nm=81.90, tu_s=0.33022)),
    "slow (Tmax 20, Tu 300 ms)": (Club(), TrapezoidTorque(tmax_nm=20.0, tu_s=0.3)),
}


def figures(r) -> dict:
    return {"release_ms": r.release_time_s * 1e3, "impact_ms": r.impact_time_s * 1e3,
            "hv_mps": r.head_speed_mps, "theta_im_rad": r.theta_im_rad}


def cells(f: dict, ref: dict | None = None) -> list[str]:
    """Release, impact, Hv, theta_im, and their differences to ref (blank without ref)."""
    out = [f"{f['release_ms']:.4f}", f"{f['impact_ms']:.4f}", f"{f['hv_mps']:.5f}", f"{f['theta_im_rad']:.5f}"]
    if ref is None:
        return out + ["", "", ""]
    return out + [f"{f['release_ms'] - ref['release_ms']:+.4f}", f"{(f['hv_mps'] / ref['hv_mps'] - 1) * 1e6:+.1f}",
                  f"{f['theta_im_rad'] - ref['theta_im_rad']:+.1e}"]


def row(label: str, f: dict, ref: dict | None = None, *extra: str) -> str:
    return "| " + " | ".join([*label.split("\t"), *cells(f, ref), *extra]) + " |"


HEAD = ("| setting | release [ms] | impact [ms] | Hv [m/s] | theta_im [rad] | d release [ms] | d Hv [ppm] "
        "| d theta_im [rad] |\n|---|---|---|---|---|---|---|---|")


def convergence(name: str, quick: bool, out: dict) -> None:
    club, torque = CASES[name]
    ea0 = default_axial_stiffness_n(club)
    ref = figures(simulate_exact(club, torque, n_elements=32 if not quick else 16,
                                 dt_s=DEFAULT_DT_S / 2))
    print(f"\n### {name}: reference N = {32 if not quick else 16}, dt = {DEFAULT_DT_S / 2:g} s, "
          f"EA = {ea0:g} N\n\n{HEAD}")
    print(row("reference", ref, ref))
    rows = {}
    for n in ((4, 8, 16) if quick else (4, 8, 16, 32)):
        f = figures(simulate_exact(club, torque, n_elements=n, dt_s=DEFAULT_DT_S))
        rows[f"N={n}"] = f
        print(row(f"N = {n}, dt = {DEFAULT_DT_S:g}", f, ref))
    for dt in ((2e-4, 1e-4) if quick else (2e-4, 1e-4, 2.5e-5)):
        f = figures(simulate_exact(club, torque, n_elements=DEFAULT_N_ELEMENTS, dt_s=dt))
        rows[f"dt={dt:g}"] = f
        print(row(f"N = {DEFAULT_N_ELEMENTS}, dt = {dt:g}", f, ref))
    for factor in ((0.1,) if quick else (0.1, 0.3, 3.0)):
        r = simulate_exact(club, torque, axial_stiffness_n=ea0 * factor)
        if r.status != "impact":
            print(f"| EA = {ea0 * factor:g} N | {r.status}: {r.message} | | | | | | |")
            continue
        f = figures(r)
        rows[f"EA={ea0 * factor:g}"] = f
        print(row(f"EA = {ea0 * factor:g} N (N = {DEFAULT_N_ELEMENTS}, dt = {DEFAULT_DT_S:g})", f, ref))
    out[f"convergence_{name}"] = {"reference": ref, **rows}


def energy(out: dict) -> None:
    print("\n### energy balance (defaults)\n\n| case | shoulder work at the end [J] | max abs(E - E0 - W) [J] "
          "| relative | max strain energy [J] |\n|---|---|---|---|---|")
    for name, (club, torque) in CASES.items():
        r = simulate_exact(club, torque)
        w = float(r.history("work_j")[-1])
        pe = float(r.history("strain_energy_j").max())
        print(f"| {name} | {w:.3f} | {r.energy_drift_j:.2e} | {r.energy_drift_j / w:.1e} | {pe:.3f} |")
        out[f"energy_{name}"] = {"work_j": w, "drift_j": r.energy_drift_j, "max_strain_j": pe}


def _modal_figures(club, torque, n_modes: int, dt_s: float) -> tuple[dict, float]:
    m = flexswing.simulate(club=club, torque=torque, options=SimulationOptions(n_modes=n_modes, dt_s=dt_s))
    t, y = m.history("time_s"), m.history("tip_deflection_m")
    return ({"release_ms": m.release_time_s * 1e3, "impact_ms": m.impact_time_s * 1e3,
             "hv_mps": m.head_speed_mps, "theta_im_rad": m.theta_im_rad},
            float(abs(y[t <= m.impact_time_s]).max()))


def modal_comparison(out: dict) -> None:
    print("\n### exact beside the modal model (exact: defaults; d = modal - exact; T: the root element's "
          "axial force at impact, T L3^2/EI measures the centrifugal stiffening the linear model lacks)\n")
    print("| case | engine | release [ms] | impact [ms] | Hv [m/s] | theta_im [rad] | d release [ms] | d Hv [ppm] "
          "| d theta_im [rad] | max tip deflection [m] | T L3^2/EI |\n|---|---|---|---|---|---|---|---|---|---|---|")
    sweep = {f"EI {ei:g}, base torque": (Club(shaft_ei_nm2=ei), TrapezoidTorque()) for ei in (320.0, 1280.0, 5120.0)}
    for name, (club, torque) in {**SMALL, **CASES, **FAST_EI80, **sweep}.items():
        r = simulate_exact(club, torque)
        ex = figures(r)
        t = r.history("time_s")
        tension = float(r.history("root_tension_n")[t <= r.impact_time_s][-1])
        stiffening = tension * club.shaft_length_m**2 / club.shaft_ei_nm2
        res = {"exact": ex, "max_tip_deflection_m": r.max_tip_deflection_m, "tension_l2_over_ei": stiffening}
        print(row(f"{name}\texact", ex, None, f"{r.max_tip_deflection_m:.4f}", f"{stiffening:.3f}"))
        for n_modes, dt in ((2, 1e-4), (4, 1e-5)):
            mf, ymax = _modal_figures(club, torque, n_modes, dt)
            print(row(f"{name}\tmodal, {n_modes} modes, RK4 {dt:g} s", mf, ex, f"{ymax:.4f}", ""))
            res[f"modal_{n_modes}"] = mf
        out[f"modal_{name}"] = res


def stiff_steps(out: dict) -> None:
    print("\n### the stiff shaft's step dependence (EI 1e4: the second mode at ~860 Hz and the axial mode "
          "at ~1.1 kHz are not phase-resolved at the default step)\n")
    print("| case | dt [s] | release [ms] | impact [ms] | Hv [m/s] | theta_im [rad] |\n|---|---|---|---|---|---|")
    for name, (club, torque) in SMALL.items():
        if not name.startswith("stiff"):
            continue
        for dt in (DEFAULT_DT_S, DEFAULT_DT_S / 2, DEFAULT_DT_S / 4):
            f = figures(simulate_exact(club, torque, dt_s=dt))
            print(f"| {name} | {dt:g} | " + " | ".join(cells(f)[:4]) + " |")
            out[f"stiff_steps_{name}_{dt:g}"] = f


def cost(out: dict) -> None:
    club, torque = CASES["base"]
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        simulate_exact(club, torque)
        times.append(time.perf_counter() - t0)
    print(f"\n### cost\n\none default exact base-case swing (N = {DEFAULT_N_ELEMENTS}, dt = {DEFAULT_DT_S:g} s): "
          f"best {min(times):.2f} s, worst {max(times):.2f} s of 3")
    out["cost_s"] = times


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer settings (a minute)")
    ap.add_argument("--json", metavar="PATH", help="write the figures as JSON")
    ap.add_argument("--parts", default="convergence,energy,modal,stiff,cost",
                    help="comma-separated subset of convergence,energy,modal,stiff,cost")
    args = ap.parse_args()
    parts = set(args.parts.split(","))
    out: dict = {}
    if "convergence" in parts:
        for name in CASES:
            convergence(name, args.quick, out)
    if "energy" in parts:
        energy(out)
    if "modal" in parts:
        modal_comparison(out)
    if "stiff" in parts:
        stiff_steps(out)
    if "cost" in parts:
        cost(out)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2, default=lambda x: None if isinstance(x, float) and math.isnan(x) else x)


if __name__ == "__main__":
    main()
