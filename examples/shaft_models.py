"""One planned swing on each shaft model: where the paper's linear model and the default
stiffened one differ, and what the geometrically exact engine says (when Exudyn is installed).

The EI 100 light club, planned on the stiffened model for 38 m/s, is swung with the same
torque on every model; each row prints the release, Hv, theta_im, the largest tip
deflection and the result's validity warnings.
"""

import importlib.util

import flexswing
from flexswing import Club, SimulationOptions

club = Club(shaft_ei_nm2=100.0)
plan = flexswing.plan(club, 38.0)
print(f"plan (stiffened model): Tmax {plan.tmax_nm:.2f} N m, Tu {plan.tu_s * 1e3:.2f} ms")
models = ["linear", "stiffened"] + (["exact"] if importlib.util.find_spec("exudyn") else [])
for model in models:
    r = flexswing.simulate(club, plan.torque, options=SimulationOptions(shaft_model=model))
    print(f"{model:<10} release {r.release_time_s * 1e3:7.2f} ms  Hv {r.head_speed_mps:6.3f} m/s  "
          f"theta_im {r.theta_im_rad:.4f} rad  largest tip deflection {r.max_tip_deflection_m:.3f} m"
          + "".join(f"\n           warning: {w}" for w in r.warnings))
