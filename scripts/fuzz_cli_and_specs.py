"""2,000 random command lines and 2,000 random specs through flexswing: the count of each outcome class.

Run: python scripts/fuzz_cli_and_specs.py (about 2 minutes). A traceback, an exception other than SpecError, a
multi-line error or an impact without its figures is a defect; the closing notes give the counts.
"""
import io, contextlib, random, collections, math, sys, traceback
import flexswing as fs
from flexswing.simulator.status import ENERGY_TOLERANCE
from flexswing.cli.main import main
rng = random.Random(20261213)
VALUES = ["-1e-3", "-inf", "inf", "nan", "0", "-0", "1e300", "5e-324", "", "abc", "D2", "zero", "zero-head", "never",
          "0.2", "7", "7.0", "116", "0.116", "1e-7", "-5"]
def val():
    return rng.choice(VALUES) if rng.random() < 0.6 else repr(rng.uniform(-100, 600))
SIM = ["--ei", "--shaft-mass", "--head-mass", "--ic", "--tmax", "--tu", "--te", "--release", "--modes", "--dt",
       "--end-time", "--damping-ratio", "--head-radius", "--arm-length", "--grip-part-length", "--shaft-model",
       "--initial-shaft", "--head-inertia", "--cpm", "--length-in", "--head-g", "--swingweight"]
CLUB = ["--length-in", "--head-g", "--shaft-g", "--grip-g", "--cpm", "--clamp-in", "--tip-weight-g", "--swingweight",
        "--moi-kgcm2", "--ei", "--head-mass", "--club", "--shaft-length-in", "--grip-length-in"]
cli = collections.Counter()
for i in range(2000):
    cmd = rng.choice(["simulate", "simulate", "club", "plan"])
    flags = SIM if cmd != "club" else CLUB
    argv = [cmd, "--json"]
    if cmd == "simulate":
        argv += ["--end-time", "0.6"]
    if cmd == "plan":
        argv += ["--head-speed", rng.choice(["38", "40", "abc", "-3", "120"])]
        flags = ["--ei", "--shaft-mass", "--head-mass", "--te", "--tmax-max", "--tu-min", "--tu-max", "--modes"]
    for _ in range(rng.randint(0, 3)):
        argv += [rng.choice(flags), val()]
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
        e = err.getvalue()
        if "Traceback" in e:
            cli["traceback"] += 1
        elif code == 2 and len(e.strip().splitlines()) != 1:
            cli["error not one line"] += 1; print("multi-line", argv, e[:200])
        else:
            cli[f"exit {code}"] += 1
            if code == 0 and cmd != "club":
                import json
                d = json.loads(out.getvalue())
                if isinstance(d, dict) and d.get("status") == "impact" and d.get("head_speed_mps") is None:
                    cli["impact without Hv"] += 1
    except SystemExit as ex:
        cli[f"SystemExit {ex.code}"] += 1
    except Exception as ex:
        cli["exception"] += 1; print("EXC", argv, repr(ex)[:200])
print("CLI:", dict(cli))
spec = collections.Counter()
ANY = [5e-324, 1e-320, 0.0, -0.0, 1e300, float("nan"), float("inf"), -1.0, "", None, True, "abc"]
FIELDS = {"shaft_ei_nm2": (1, 2000), "shaft_mass_kg": (0.001, 0.3), "head_mass_kg": (0, 1), "head_radius_m": (0, 0.05),
          "shaft_length_m": (0.1, 1.5)}
for i in range(2000):
    kw = {}
    for f, (lo, hi) in FIELDS.items():
        r = rng.random()
        if r < 0.15:
            kw[f] = rng.choice(ANY)
        elif r < 0.7:
            kw[f] = rng.uniform(lo, hi)
    try:
        club = fs.Club(**kw)
        torque = fs.TrapezoidTorque(rng.uniform(0, 500), rng.uniform(0.06, 0.6), 0.05)
        opts = fs.SimulationOptions(n_modes=rng.randint(0, 4), end_time_s=1.0)
        release = fs.ReleaseAtTime(rng.uniform(0, 0.5)) if opts.n_modes == 0 or rng.random() < 0.3 else fs.ReleaseAtZeroCrossing()
        r = fs.simulate(club=club, torque=torque, options=opts, release=release, keep="events")
        spec[r.status.value] += 1
        if r.status.value == "impact":
            if not (math.isfinite(r.head_speed_mps) and r.head_speed_mps > 0):
                spec["impact, bad Hv"] += 1
            if r.release_time_s > r.impact_time_s:
                spec["release after impact"] += 1
            if abs(r.energy_error) > ENERGY_TOLERANCE:
                spec["impact, energy off"] += 1
    except fs.SpecError:
        spec["SpecError"] += 1
    except Exception as ex:
        spec["other exception"] += 1; print("SPEC EXC", kw, repr(ex)[:200])
print("specs:", dict(spec))
