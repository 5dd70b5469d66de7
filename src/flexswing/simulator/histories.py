"""The time histories of a run by name: the states, and what follows from them (head, torque, energies).

One function computes them for the steps of a swing and for the single state of an event
(:meth:`SwingResult.impact_row`), so that the two always agree.
"""

from __future__ import annotations

import numpy as np

from flexswing.common.numerics import readonly
from flexswing.simulator.compiled import call
from flexswing.simulator.integrators import RawSwing


def tip_readouts(states: np.ndarray, system) -> dict[str, np.ndarray]:
    """The shaft's tip relative to the rigid club at modal states (k, dim), by history name:
    ``tip_deflection_m`` sum phi_i(L) q_i, ``tip_slope_rad`` sum phi_i'(L) q_i and
    ``tip_deflection_rate_mps`` sum phi_i(L) q_i' (the histories' columns, and the delivery's
    figures at impact of the batched loop's impact states)."""
    m = 2 + system.first_moment.shape[0]
    q, qd = states[:, 2:m], states[:, m + 2:2 * m]
    return {"tip_deflection_m": q @ system.tip_deflection, "tip_slope_rad": q @ system.tip_slope,
            "tip_deflection_rate_mps": qd @ system.tip_deflection}


def history_table(raw: RawSwing, system) -> dict[str, np.ndarray]:
    """Every time history of a run, by name (units in result.HISTORY_UNITS)."""
    n = system.first_moment.shape[0]
    m = 2 + n
    ys = np.ascontiguousarray(raw.states)
    derived = call("history_columns", np.ascontiguousarray(raw.time_s), ys, system, single_swing=True)
    q, qd = ys[:, 2:m], ys[:, m + 2:2 * m]
    energy = derived[:, 5:8]
    tips = tip_readouts(ys, system)
    out = {
        "time_s": raw.time_s,
        "theta1_rad": ys[:, 0], "theta2_rad": ys[:, 1],
        "omega1_rad_s": ys[:, m], "omega2_rad_s": ys[:, m + 1],
        "tip_deflection_m": tips["tip_deflection_m"], "head_deflection_m": q @ system.head_deflection,
        "head_x_m": derived[:, 0], "head_y_m": derived[:, 1],
        "head_speed_mps": np.hypot(derived[:, 2], derived[:, 3]),
        "torque_nm": derived[:, 4],
        "kinetic_energy_j": energy[:, 0], "gravity_energy_j": energy[:, 1],
        "strain_energy_j": energy[:, 2], "total_energy_j": energy.sum(axis=1),
        "work_j": ys[:, 2 * m],
        "wrist_locked": raw.wrist_locked.astype(float),
    }
    for i in range(n):
        out[f"q{i + 1}_m"] = q[:, i]
        out[f"q{i + 1}dot_mps"] = qd[:, i]
    # after the modal columns, so that the columns before them keep their places
    out["tip_slope_rad"] = tips["tip_slope_rad"]
    out["tip_deflection_rate_mps"] = tips["tip_deflection_rate_mps"]
    return {k: readonly(v) for k, v in out.items()}
