"""Random and hostile files and folders through the newer surfaces: the count of each outcome class (issue 20).

Run: PYTHONPATH=src python scripts/fuzz_files.py [--cases 5200] [--seed 20] (some 10 to 15 minutes on two cores).

Each case writes one input (a shaft-profile CSV, a measured-swing CSV, a TOML club file, a catalog, a trials
file) or one command line (club, compare, sweep), most of them a VALID file (written by the package's own
writers or from the documented format) with one or two mutations, so that most reach the code past the
first parse error. Files are read by their reader (``read_profile_csv``, ``read_measured_csv``,
``read_club_file``, ``read_catalog``); a share of them, and every command line, also run through
``flexswing.cli.main(argv)`` in this process, stdout and stderr captured, under a hang guard (SIGALRM).

Outcome classes: exit 0, 1, 2 (or a reader's refusal / success), and the defects: ``traceback`` (an exception
escaping main or a reader other than its ValueError/OSError, "Traceback" in stderr), ``not one line`` (an
error of more or fewer than one line), ``hang`` (past the guard; a FIFO given as input must be refused, not
read) and ``inconsistent`` (exit 0 with an unphysical or inconsistent answer: the reason is kept, e.g.
frequencies not ascending, a saved club that loads as another, a sweep.json that does not describe its
results, a plan that misses its head speed, a write outside the case's folder, a raw control character or
"nan" in the output). Prints a table per surface and class, the first examples of each defect, and exits 1
when any defect was found.
"""
from __future__ import annotations

import argparse
import codecs
import collections
import contextlib
import hashlib
import io
import json
import math
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
import warnings
from pathlib import Path

from flexswing.cli.main import main

HANG_S = 60.0          # a case running longer than this is a hang (a fitted club takes 3 to 25 s on a busy machine)
FIFO_HANG_S = 4.0      # a case whose input is a FIFO: refused at once, or blocked reading it
VERBOSE = False
DEFECTS = ("traceback", "not one line", "hang", "inconsistent")
CONTROL = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f\x9b]")
NAN = re.compile(r"\bnan\b")    # as Python formats a NaN ("NaN" in a range text is the rule, not a value)
# Which issue-20 item a tag or reason belongs to (for the report and the test's xfail markers).
FIXED_TAGS = frozenset({"binary", "utf16", "huge-field", "near-duplicate", "bom", "many-rows"})   # items 1, 6, 11
# hostile paths and outputs whose fixes (items 7, 12) are not on main yet
OPEN_TAGS = frozenset({"fifo", "device", "control", "control-name", "save-fifo", "save-symlink-out",
                       "save-dangling-symlink", "save-directory"})


class Hang(BaseException):
    """Raised by the alarm: not an Exception, so no handler of the package catches it."""


def _alarm(signum, frame):
    raise Hang()


# --- mutations of a CSV text --------------------------------------------------------------------
HOSTILE_CELLS = ["nan", "NaN", "inf", "-inf", "-1", "0", "-0", "1e300", "5e-324", "", "abc", "1,5", "0x10", " ",
                 "1e-300", "\x1b[31mred", "\u202e", "9" * 400, "1_0", "+", "-"]


def pick(rng: random.Random, good: list[str], bad: list[str], p_bad: float = 0.12) -> str:
    """A value: mostly a good one, so that one hostile entry (not five) decides a case's fate."""
    return rng.choice(bad) if rng.random() < p_bad else rng.choice(good)


def _split(line: str) -> list[str]:
    return line.split(",")


def mutate_csv(rng: random.Random, lines: list[str], numeric_from: int, kinds: list[str]
               ) -> tuple[list[str], list[str]]:
    """Mutate a CSV's lines (the data rows start at ``numeric_from``); returns the lines and the tags applied."""
    tags = []
    lines = list(lines)
    data = list(range(numeric_from, len(lines)))
    for _ in range(rng.choice([0, 0, 1, 1, 1, 2, 3])):
        kind = rng.choice(kinds)
        if not data and kind not in ("header-unit", "header-drop", "empty"):
            continue
        if kind in ("header-unit", "header-drop") and not 0 < numeric_from <= len(lines):
            continue
        if kind == "perturb":          # a plausible change: the file stays valid mostly
            i = rng.choice(data)
            cells = _split(lines[i])
            k = rng.randrange(len(cells))
            try:
                cells[k] = repr(float(cells[k]) * rng.uniform(0.7, 1.4))
            except ValueError:
                pass
            lines[i] = ",".join(cells)
        elif kind == "hostile-cell":
            i = rng.choice(data)
            cells = _split(lines[i])
            cells[rng.randrange(len(cells))] = rng.choice(HOSTILE_CELLS)
            lines[i] = ",".join(cells)
        elif kind == "negative":
            i = rng.choice(data)
            cells = _split(lines[i])
            k = rng.randrange(len(cells))
            cells[k] = "-" + cells[k].lstrip("-")
            lines[i] = ",".join(cells)
        elif kind == "near-duplicate":  # a station (a sample) a hair beyond another, the same values
            i = rng.choice(data)
            cells = _split(lines[i])
            try:
                cells[0] = repr(float(cells[0]) + rng.choice([1e-12, 1e-10, 1e-7, 1e-6, 1e-4]))
            except ValueError:
                continue
            lines.insert(i + 1, ",".join(cells))
            data.append(len(lines) - 1)
        elif kind == "duplicate-row":
            i = rng.choice(data)
            lines.insert(i, lines[i])
            data.append(len(lines) - 1)
        elif kind == "drop-rows":
            keep = rng.randint(0, 3)
            lines = lines[:numeric_from] + lines[numeric_from:numeric_from + keep]
            data = list(range(numeric_from, len(lines)))
        elif kind == "shuffle":
            body = lines[numeric_from:]
            rng.shuffle(body)
            lines = lines[:numeric_from] + body
        elif kind == "extra-column":
            i = rng.choice(data)
            lines[i] += "," + rng.choice(["1", "", "x"])
        elif kind == "missing-cell":
            i = rng.choice(data)
            lines[i] = ",".join(_split(lines[i])[:-1])
        elif kind == "huge-field":
            i = rng.choice(data)
            cells = _split(lines[i])
            cells[rng.randrange(len(cells))] = "1" * rng.choice([131_073, 200_000, 600_000])
            lines[i] = ",".join(cells)
        elif kind == "many-rows":
            last = _split(lines[-1])
            try:
                x0 = float(last[0])
            except ValueError:
                continue
            n = rng.choice([2_100, 5_000, 210_000])
            step = 1e-4
            lines += [",".join([repr(x0 + step * (k + 1))] + last[1:]) for k in range(n)]
        elif kind == "comment-blank":
            i = rng.randint(0, len(lines))
            lines.insert(i, rng.choice(["", "# a comment", "   ", "#", ",,,"]))
        elif kind == "quoted":
            i = rng.choice(data)
            lines[i] = ",".join(f'"{c}"' for c in _split(lines[i]))
        elif kind == "control":
            i = rng.choice(range(len(lines)))
            lines[i] = lines[i] + rng.choice(["\x1b[2J", "\x07", "\x00", "\r", "\u2028"])
        elif kind == "header-unit":
            cells = _split(lines[numeric_from - 1])
            k = rng.randrange(len(cells))
            cells[k] = re.sub(r"\[.*?\]", rng.choice(["[m]", "[mm]", "[in]", "[ms]", "[s]", "[deg]", "[kg]",
                                                      "[lbf in^2]", "[g/in]", "[]", "[furlong]", ""]), cells[k])
            lines[numeric_from - 1] = ",".join(cells)
        elif kind == "header-drop":
            cells = _split(lines[numeric_from - 1])
            del cells[rng.randrange(len(cells))]
            lines[numeric_from - 1] = ",".join(cells)
        elif kind == "empty":
            lines = []
            data = []
        tags.append(kind)
    return lines, tags


def encode(rng: random.Random, text: str, tags: list[str]) -> bytes:
    """The file's bytes: mostly UTF-8; sometimes a BOM, UTF-16, CRLF, binary junk or a truncation."""
    r = rng.random()
    if r < 0.05:
        tags.append("bom")
        return codecs.BOM_UTF8 + text.encode("utf-8")
    if r < 0.09:
        tags.append("utf16")
        return text.encode("utf-16")
    if r < 0.12:
        tags.append("binary")
        junk = bytes(rng.randrange(256) for _ in range(rng.choice([1, 64, 4096])))
        return junk if rng.random() < 0.5 else text.encode("utf-8")[:200] + junk
    if r < 0.15:
        tags.append("latin-1")
        return (text + "\n# caf\u00e9 \u00b5m").encode("latin-1", errors="replace")
    if r < 0.19:
        tags.append("crlf")
        return text.replace("\n", "\r\n").encode("utf-8")
    if r < 0.21:
        tags.append("truncated")
        b = text.encode("utf-8")
        return b[:rng.randrange(len(b) + 1)]
    return text.encode("utf-8")


# --- the case's folder: inputs, outputs, and what lies outside ------------------------------------
class Case:
    """One case's folder: ``in/`` (its inputs), ``out/`` (where it may write), and the outside it must not touch."""

    def __init__(self, root: Path, index: int, plain: bool = False):
        self.root = root
        self.plain = plain             # no hostile path in place of a file (for the runs that skip those)
        self.dir = root / f"case-{index}"
        self.inp, self.out = self.dir / "in", self.dir / "out"
        self.inp.mkdir(parents=True)
        self.out.mkdir()
        self.fifo = False
        self.device = False
        self.allowed: list[Path] = [self.out]
        self.inputs_text = ""          # what the case's inputs say (so "nan" typed by the user is not a defect)

    def special(self, rng: random.Random, name: str, tags: list[str]) -> Path | None:
        """Sometimes a hostile path in place of a file: a FIFO, a directory, a dangling symlink, a device."""
        r = rng.random()
        p = self.inp / name
        if self.plain:
            return None
        if r < 0.006:
            os.mkfifo(p)
            self.fifo = True
            tags.append("fifo")
        elif r < 0.016:
            p.mkdir()
            tags.append("directory")
        elif r < 0.026:
            os.symlink(self.root / "outside" / "nowhere", p)
            tags.append("dangling-symlink")
        elif r < 0.029:
            p = Path(rng.choice(["/dev/null", "/dev/zero"]))
            self.fifo = self.device = True    # a device: refused at once, or read for ever
            tags.append("device")
        else:
            return None
        return p

    def write(self, rng: random.Random, name: str, data: bytes, tags: list[str], link: float = 0.03) -> Path:
        p = self.special(rng, name, tags)
        if p is not None:
            return p
        p = self.inp / name
        if rng.random() < link:      # a symlink to the real file elsewhere in in/: reads as the file
            real = self.inp / ("real-" + name)
            real.write_bytes(data)
            os.symlink(real, p)
            tags.append("symlink")
        else:
            p.write_bytes(data)
        self.inputs_text += data[:100_000].decode("utf-8", "replace")
        return p

    def snapshot(self) -> dict:
        """Every file under the fuzz root outside the allowed folders: path -> (size, mtime, digest of the head)."""
        snap = {}
        for dirpath, dirnames, filenames in os.walk(self.root, followlinks=False):
            d = Path(dirpath)
            if any(d == a or a in d.parents for a in self.allowed):
                dirnames[:] = []
                continue
            if d.name == "sweeps" and d.parent == self.root:
                dirnames[:] = []
                continue
            for f in filenames:
                p = d / f
                try:
                    st = os.lstat(p)
                    head = b""
                    if os.path.isfile(p) and not os.path.islink(p):
                        with open(p, "rb") as fh:
                            head = fh.read(4096)
                    snap[str(p)] = (st.st_size, st.st_mtime_ns, hashlib.sha1(head).hexdigest())
                except OSError:
                    snap[str(p)] = None
        return snap

    def close(self):
        shutil.rmtree(self.dir, ignore_errors=True)


@contextlib.contextmanager
def memory_cap(on: bool, extra_bytes: int = 3 << 30):
    """With ``on``, at most ``extra_bytes`` more address space while a case runs: a device read for ever (a line
    of /dev/zero never ends) raises MemoryError instead of filling the shared machine's memory."""
    if not on:
        yield
        return
    import resource
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    with open("/proc/self/statm") as fh:
        size = int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    cap = size + extra_bytes if hard == resource.RLIM_INFINITY else min(hard, size + extra_bytes)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def run_main(argv: list[str], guard_s: float, capped: bool = False) -> tuple[str, int | None, str, str]:
    """(outcome, exit code, stdout, stderr) of main(argv) in this process, under the hang guard."""
    with memory_cap(capped):
        return _run_main(argv, guard_s)


def _run_main(argv: list[str], guard_s: float) -> tuple[str, int | None, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = None
    outcome = None
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, guard_s)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), warnings.catch_warnings(record=True):
            warnings.simplefilter("always")
            code = main(argv)
    except Hang:
        outcome = "hang"
    except BaseException:   # noqa: BLE001 - any escape is the defect counted
        outcome = "traceback"
        err.write("\n" + traceback.format_exc())
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    e = err.getvalue()
    if outcome is None:
        if "Traceback (most recent call last)" in e:
            outcome = "traceback"
        elif code in (1, 2) and len([ln for ln in e.splitlines() if ln.strip()]) != 1:
            outcome = "not one line"
        elif code in (0, 1, 2):
            outcome = f"exit {code}"
        else:
            outcome = f"exit {code}"
    return outcome, code, out.getvalue(), e


def run_reader(fn, guard_s: float, capped: bool = False):
    """(outcome, value or message): a reader's success, its refusal (ValueError/OSError), a traceback or a hang."""
    with memory_cap(capped):
        return _run_reader(fn, guard_s)


def _run_reader(fn, guard_s: float):
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, guard_s)
    try:
        with warnings.catch_warnings(record=True):
            warnings.simplefilter("always")
            return "read", fn()
    except Hang:
        return "hang", "blocked"
    except (ValueError, OSError) as exc:
        msg = str(exc)
        return ("refused" if "\n" not in msg.strip() else "not one line"), msg
    except BaseException:   # noqa: BLE001
        return "traceback", traceback.format_exc()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


# --- consistency checks of a success ------------------------------------------------------------
def _finite_pos(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0


def check_club_json(rep: dict) -> str | None:
    f = rep.get("natural_frequencies_hz") or []
    if not f or not all(_finite_pos(v) for v in f):
        return "club frequencies not finite and positive"
    if any(b <= a for a, b in zip(f, f[1:])):
        return "club frequencies not ascending"
    if not _finite_pos(rep.get("club_ic_kgm2")):
        return "club Ic not finite and positive"
    for k in ("head_g", "shaft_g", "total_mass_g", "frequency_cpm", "length_in", "moi_butt_kgcm2"):
        if not _finite_pos(rep.get(k)):
            return f"club {k} not finite and positive"
    if not (isinstance(rep.get("grip_g"), (int, float)) and math.isfinite(rep["grip_g"]) and rep["grip_g"] >= 0):
        return "club grip_g not finite and >= 0"
    return None


def output_check(case: Case, stdout: str, stderr: str, argv: list[str]) -> str | None:
    """A raw control character, or "nan" the user did not type, in what reaches the terminal."""
    text = stdout + stderr
    if CONTROL.search(text):
        return "raw control character in the output"
    typed = " ".join(argv) + case.inputs_text
    if NAN.search(text) and not NAN.search(typed):
        return "'nan' in a message"
    return None


def rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


# --- the fuzzer -----------------------------------------------------------------------------------
class Fuzzer:
    def __init__(self, root: Path, seed: int, only_tags: frozenset | None = None, log=print,
                 skip_tags: frozenset = frozenset()):
        self.root = root
        self.rng = random.Random(seed)
        self.only_tags = only_tags
        self.skip_tags = skip_tags
        self.log = log
        self.counts: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
        self.examples: dict[str, list] = collections.defaultdict(list)
        self.reasons: collections.Counter = collections.Counter()
        self.seconds: collections.Counter = collections.Counter()
        self.peak_kb = 0
        self.groups: dict = {}    # (class, surface, cause) -> [count, the first (tags, argv, stderr line)]
        self.inputs = 0
        self.index = 0
        (root / "outside").mkdir(parents=True, exist_ok=True)
        (root / "outside" / "victim.txt").write_text("not yours\n")
        (root / "outside" / "victim-dir").mkdir(exist_ok=True)
        (root / "sweeps").mkdir(exist_ok=True)
        self.bases = self._bases()

    # the valid bases, written by the package's own writers
    def _bases(self) -> dict:
        import flexswing as fs
        from flexswing.clubs import files as clubfiles
        from flexswing.lab.swingfiles import write_measured_csv
        from flexswing.lab.virtual_robot import VirtualRobot

        tmp = self.root / "bases"
        tmp.mkdir(exist_ok=True)
        profile, _ = clubfiles.read_profile_csv(clubfiles.preset_path("driver-R-profile").with_suffix(".csv"))
        clubfiles.write_profile_csv(profile, tmp / "p-in.csv", "in")
        clubfiles.write_profile_csv(profile, tmp / "p-m.csv", "m")
        measured = VirtualRobot(sample_hz=1000.0, angle_noise_rad=1e-4, deflection_noise_m=1e-4,
                                seed=1).measure(fs.TrapezoidTorque(80.0, 0.3, 0.05))
        write_measured_csv(tmp / "m.csv", measured)
        m_lines = (tmp / "m.csv").read_text().splitlines()
        # a lighter record for identify through main: every 2nd sample (500 Hz), fewer rows to fit
        head = [ln for ln in m_lines if ln.startswith("#") or ln.startswith("t [")]
        body = [ln for ln in m_lines if ln not in head]
        return {"profiles": [(tmp / "p-in.csv").read_text().splitlines(), (tmp / "p-m.csv").read_text().splitlines(),
                             ["# from the tip, EI in lbf in^2", "from_tip [in],EI [lbf in^2],mass [g/in]",
                              "0,6000,1.3", "10,9000,1.35", "25,16000,1.45", "38,21000,1.6", "44,22000,1.65"]],
                "measured": head + body, "measured_light": head + body[::2],
                "presets": clubfiles.preset_names()}

    def _keep(self, tags: list[str]) -> bool:
        if self.skip_tags.intersection(tags):
            return False
        return self.only_tags is None or bool(self.only_tags.intersection(tags))

    def record(self, surface: str, outcome: str, argv, first: str, tags: list[str], reason: str | None = None):
        cls = outcome
        if reason is not None:
            cls = "inconsistent"
            self.reasons[(surface, reason)] += 1
        self.counts[surface][cls] += 1
        if cls in DEFECTS:
            cause = reason if reason is not None else cause_of(cls, tags, first)
            group = self.groups.setdefault((cls, surface, cause), [0, (tags, argv, first[:300])])
            group[0] += 1

    def command(self, case: Case, surface: str, argv: list[str], tags: list[str], check=None,
                must_succeed: bool = False):
        """Run one command line of a case and record its outcome; ``check(stdout)`` -> reason or None."""
        self.inputs += 1
        t0 = time.time()
        before = case.snapshot()
        outcome, code, out, err = run_main(argv, FIFO_HANG_S if case.fifo else HANG_S, True)
        reason = None
        if outcome.startswith("exit"):
            after = case.snapshot()
            if after != before:
                changed = sorted(set(after.items()) ^ set(before.items()))
                reason = f"wrote outside its --out folder ({Path(changed[0][0]).name})"
            else:
                reason = output_check(case, out, err, argv)
            if reason is None and code == 0 and check is not None:
                try:
                    reason = check(out)
                except Exception as exc:   # noqa: BLE001 - a check that cannot read the answer is a finding
                    reason = f"answer unreadable ({type(exc).__name__}: {str(exc)[:80]})"
        first = next((ln for ln in err.splitlines() if ln.strip()), "")
        if must_succeed and reason is None and outcome in ("exit 1", "exit 2"):
            reason = "a file the package wrote is refused when read back"
        if outcome in ("traceback",):
            first = err.strip().splitlines()[-1] if err.strip() else first
        self.record(surface, outcome, argv, first, tags, reason)
        self.seconds[surface] += time.time() - t0
        self._memory(surface, tags)
        if VERBOSE:
            print(f"{time.time() - t0:6.1f}s {outcome:<10s} {surface}: {tags} {first[:160]!r}", file=sys.stderr)
        return outcome, code, out, err

    def reader(self, surface: str, fn, tags: list[str], case: Case, check=None):
        self.inputs += 1
        t0 = time.time()
        outcome, value = run_reader(fn, FIFO_HANG_S if case.fifo else HANG_S, True)
        reason = None
        if outcome == "read" and check is not None:
            reason = check(value)
        first = value if isinstance(value, str) else ""
        if outcome == "traceback":
            first = value.strip().splitlines()[-1]
        elif outcome == "refused" and CONTROL.search(value):
            reason = "raw control character in the output"
        self.record(surface + " (reader)", outcome, ["<reader>", *tags], first, tags, reason)
        self.seconds[surface + " (reader)"] += time.time() - t0
        self._memory(surface + " (reader)", tags)

    def _memory(self, surface: str, tags: list[str]):
        import resource
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss   # kB
        if peak > self.peak_kb + (500 << 10) and self.log:
            self.log(f"peak memory {peak >> 10} MB after a {surface} case {tags}", file=sys.stderr)
        self.peak_kb = max(self.peak_kb, peak)

    # --- surfaces ------------------------------------------------------------------------------
    def profile_case(self, deep: bool):
        from flexswing.clubs.files import read_profile_csv
        rng = self.rng
        base = rng.choice(self.bases["profiles"])
        start = 2
        lines, tags = mutate_csv(rng, base, start, ["perturb", "perturb", "hostile-cell", "negative", "near-duplicate",
                                                     "near-duplicate", "duplicate-row", "drop-rows", "shuffle",
                                                     "extra-column", "missing-cell", "huge-field", "many-rows",
                                                     "comment-blank", "quoted", "control", "header-unit",
                                                     "header-drop", "empty"])
        if rng.random() < 0.05:    # metres typed as inches: the stations of the m file under an [in] header
            lines = [ln.replace("x [m]", "x [in]") for ln in self.bases["profiles"][1]]
            tags.append("metres-as-inches")
        data = encode(rng, "\n".join(lines) + "\n", tags)
        if not self._keep(tags):
            return
        case = self.new_case()
        try:
            path = case.write(rng, "shaft.csv", data, tags)

            def good(v):
                prof, _ = v
                xs = list(prof.x_m)
                if any(b <= a for a, b in zip(xs, xs[1:])) or not all(map(math.isfinite, xs)):
                    return "profile stations not finite and increasing"
                if not all(_finite_pos(float(e)) for e in prof.ei_nm2) or not all(
                        _finite_pos(float(m)) for m in prof.mass_per_length_kg_m):
                    return "profile EI or mass not finite and positive"
                return None

            self.reader("profile", lambda: read_profile_csv(path), tags, case, good)
            if deep:
                argv = ["club", "--shaft-profile", str(path), "--json"]
                if rng.random() < 0.3:
                    argv += ["--modes", rng.choice(["1", "2", "4", "6"])]
                if rng.random() < 0.3:
                    argv += rng.choice([["--cpm", "250"], ["--length-in", "45"], ["--head-g", "205"],
                                        ["--ei", "60"], ["--shaft-g", "70"], ["--length-in", "1.143"]])
                self.club_command(case, "club --shaft-profile", argv, tags)
        finally:
            case.close()

    def club_command(self, case: Case, surface: str, argv: list[str], tags: list[str]):
        """A club command, with a --save round trip some of the time (a saved club must load as the same club)."""
        rng = self.rng
        save = None
        if rng.random() < 0.35:
            r = rng.random()
            save = case.out / "saved.toml"
            if r < 0.06:   # --save names the path: a symlink there is followed as the user asked
                os.symlink(self.root / "outside" / "victim.txt", save)
                tags = tags + ["save-symlink-out"]
                case.allowed.append(self.root / "outside")
            elif r < 0.1:
                os.symlink(self.root / "outside" / "new.toml", save)
                tags = tags + ["save-dangling-symlink"]
                case.allowed.append(self.root / "outside")
            elif r < 0.13:
                os.mkfifo(save)
                tags = tags + ["save-fifo"]
            elif r < 0.16:
                save.mkdir()
                tags = tags + ["save-directory"]
            argv = argv + ["--save", str(save)]
        outcome, code, out, err = self.command(case, surface, argv, tags, check=lambda o: check_club_json(json.loads(o))
                                               if "--json" in argv else None)
        if code == 0 and save is not None and save.is_file() and not save.is_symlink() and "--json" in argv:
            original = json.loads(out)
            args2 = ["club", "--club-file", str(save), "--json"] + (
                ["--modes", argv[argv.index("--modes") + 1]] if "--modes" in argv else [])
            robot = [a for a in argv if a.startswith("--arm") or a.startswith("--grip-part")]
            if robot:
                return   # the robot flags are not saved: the round trip is in the same robot only

            def same(o):
                loaded = json.loads(o)
                bad = check_club_json(loaded)
                if bad:
                    return bad
                f0, f1 = original["natural_frequencies_hz"], loaded["natural_frequencies_hz"]
                if len(f0) != len(f1) or any(rel(a, b) > 1e-9 for a, b in zip(f0, f1)):
                    return "saved club loads with other frequencies"
                if rel(original["club_ic_kgm2"], loaded["club_ic_kgm2"]) > 1e-9:
                    return "saved club loads with another Ic"
                return None

            self.command(case, "club --save round trip", args2, tags + ["round-trip"], check=same, must_succeed=True)

    def toml_case(self, deep: bool):
        from flexswing.clubs import files as clubfiles
        rng = self.rng
        preset = rng.choice(self.bases["presets"])
        text = clubfiles.preset_path(preset).read_text()
        lines = text.splitlines()
        tags = [f"preset {preset}"]
        for _ in range(rng.choice([0, 0, 1, 1, 2])):
            kind = rng.choice(["value", "value", "nan", "unknown", "type", "string", "profile-path", "dup", "syntax",
                               "control-name", "huge", "drop", "si", "units", "swingweight"])
            keyed = [i for i, ln in enumerate(lines) if "=" in ln and not ln.lstrip().startswith("#")]
            if not keyed and kind not in ("unknown", "si", "syntax"):
                continue
            i = rng.choice(keyed) if keyed else 0
            key = lines[i].split("=")[0].strip() if keyed else "x"
            if kind == "value":
                lines[i] = f"{key} = {rng.choice(['0', '-5', '1e300', '5e-324', '1.0e3', '3', '0.5', '250', '45'])}"
            elif kind == "nan":
                lines[i] = f"{key} = {rng.choice(['nan', 'inf', '-inf', '+nan'])}"
            elif kind == "unknown":
                lines.append(rng.choice(["colour = 'red'", "length_m = 1.1", "cmp = 250", "[table]\nx = 1"]))
            elif kind == "type":
                lines[i] = key + " = " + rng.choice(["true", "[1, 2]", "{a = 1}", "1979-05-27", '"250"'])
            elif kind == "string":
                text = rng.choice(["", "x" * 5000, "D2", "Z9", "A0", "G10", "g10", "D2.55"])
                lines[i] = f"{key} = {json.dumps(text)}"
            elif kind == "profile-path":
                lines.append("shaft_profile = " + json.dumps(rng.choice(
                    ["../../../etc/passwd", "/etc/hostname", "nope.csv", "", ".", "../outside/victim.txt",
                     "shaft.csv", "/dev/zero"])))
            elif kind == "dup":
                lines.append(lines[i])
            elif kind == "syntax":
                lines.insert(rng.randrange(len(lines) + 1), rng.choice(["= 3", "x = ", "[[", "a = 'unterminated",
                                                                        "\x00", "cpm = 2 5 0"]))
            elif kind == "control-name":
                lines = [ln for ln in lines if not ln.startswith("name")] + [
                    "name = " + json.dumps(rng.choice(["\x1b[31mred\x1b[0m", "a\u202eb", "bell\x07", "cr\rlf"]))]
            elif kind == "huge":
                lines.append("description = " + json.dumps("d" * rng.choice([10_000, 2_000_000])))
            elif kind == "drop":
                del lines[i]
            elif kind == "si":
                lines = [ln for ln in lines if ln.startswith(("name", "source", "description", "#"))]
                lines += [f"ei = {rng.choice(['80', '60', '0.5', '3000', '-1'])}",
                          f"shaft_mass = {rng.choice(['0.075', '75', '0'])}", "head_mass = 0.2"]
            elif kind == "units":   # metres typed as inches, grams as kilograms
                lines.append(rng.choice(["length_in = 1.143", "head_g = 0.2", "shaft_g = 0.065", "clamp_in = 0.127",
                                         "cpm = 30", "moi_kgcm2 = 0.28"]))
            elif kind == "swingweight":
                lines.append("swingweight = " + json.dumps(rng.choice(["D2", "Z9", "A0", "G10", "D", "D2.5", "d4"])))
            tags.append(kind)
        data = encode(rng, "\n".join(lines) + "\n", tags)
        if not self._keep(tags):
            return
        case = self.new_case()
        try:
            if preset == "driver-R-profile":
                shutil.copy(clubfiles.preset_path(preset).with_suffix(".csv"), case.inp / "driver-R-profile.csv")
            (case.inp / "shaft.csv").write_text("\n".join(self.bases["profiles"][0]) + "\n")
            path = case.write(rng, "club.toml", data, tags)
            self.reader("toml", lambda: clubfiles.read_club_file(path), tags, case, None)
            if deep:
                argv = ["club", "--club-file", str(path)] + (["--json"] if rng.random() < 0.85 else [])
                if rng.random() < 0.2:
                    argv += rng.choice([["--cpm", "30"], ["--head-g", "205"], ["--ei", "70"], ["--swingweight", "Z9"],
                                        ["--length-in", "1.143"], ["--grip-part-length", "0.12"]])
                self.club_command(case, "club --club-file", argv, tags)
        finally:
            case.close()

    def preset_save_case(self):
        """Every preset saved and loaded again (item 2: a saved club is the same club)."""
        rng = self.rng
        case = self.new_case()
        try:
            preset = rng.choice(self.bases["presets"])
            argv = ["club", "--club", preset, "--json"]
            if rng.random() < 0.3:
                argv += rng.choice([["--head-g", "210"], ["--ei", "70"], ["--cpm", "260"], ["--swingweight", "D4"]])
            self.club_command(case, "club --club (preset)", argv, [f"preset {preset}"])
        finally:
            case.close()

    def measured_case(self, deep: bool):
        from flexswing.lab.swingfiles import read_measured_csv
        rng = self.rng
        base = list(self.bases["measured_light" if deep else "measured"])
        hdr = next(i for i, ln in enumerate(base) if ln.startswith("t ["))
        lines, tags = mutate_csv(rng, base, hdr + 1, ["perturb", "hostile-cell", "negative", "near-duplicate",
                                                      "duplicate-row", "drop-rows", "shuffle", "extra-column",
                                                      "missing-cell", "huge-field", "many-rows", "comment-blank",
                                                      "quoted", "control", "header-unit", "header-drop", "empty"])
        r = rng.random()
        if r < 0.08 and len(lines) > hdr + 5:        # pre-trigger samples: a logger's t < 0 rows
            first = _split(lines[hdr + 1])
            pre = [",".join([repr(-k * 1e-3)] + first[1:]) for k in range(rng.choice([1, 10, 100]), 0, -1)]
            lines = lines[:hdr + 1] + pre + lines[hdr + 1:]
            tags.append("pre-trigger")
        elif r < 0.14:                                 # ms typed as s: the header says [ms], the values are s
            lines = [ln.replace("t [s]", "t [ms]") for ln in lines]
            tags.append("s-as-ms")
        elif r < 0.18:
            lines = [ln.replace("theta1 [rad]", "theta1 [deg]") for ln in lines]
            tags.append("rad-as-deg")
        elif r < 0.24:
            rel_line = rng.choice(["# release_time [s] = -0.1", "# release_time = 0.2", "# release_time [ms] = 208",
                                   "# release_time [s] = nan", "# release_time [s] = 99", "# release_time [h] = 1",
                                   "# release_time [s] = 0.2\n# release_time [s] = 0.21"])
            lines = [ln for ln in lines if not ln.startswith("# release_time")]
            lines.insert(0, rel_line)
            tags.append("release-comment")
        data = encode(rng, "\n".join(lines) + "\n", tags)
        if not self._keep(tags):
            return
        case = self.new_case()
        try:
            path = case.write(rng, "swing.csv", data, tags)

            def good(m):
                import numpy as np
                t = np.asarray(m.time_s)
                if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0)):
                    return "measured times not finite and increasing"
                for name in ("theta1_rad", "theta2_rad", "torque_nm"):
                    if not np.all(np.isfinite(getattr(m, name))):
                        return f"measured {name} not finite"
                return None

            self.reader("measured", lambda: read_measured_csv(path), tags, case, good)
            if deep:
                argv = ["identify", "--measured", str(path), "--json", "--fit",
                        rng.choice(["ei", "ei", "ei,torque_gain"])]
                if rng.random() < 0.2:
                    argv += rng.choice([["--modes", "1"], ["--dt", "0.002"], ["--ei", "70"]])
                self.command(case, "identify --measured", argv, tags, check=check_identify)
        finally:
            case.close()

    def catalog_case(self, deep: bool):
        from flexswing.sweeps.catalogs import read_catalog
        rng = self.rng
        rows = [rng.choices(["stiff,100,0.075,0.2,,,,", "soft,60,,0.21,,,,", "mid,80,,,,,,", ",70,0.07,0.2,,,,",
                             "preset,,,,paper-ei80,,,", "fitted,,,,driver-R,250,205,", "profiled,,,,,,,shaft.csv"],
                            [5, 5, 5, 5, 5, 1, 1])[0] for _ in range(rng.choice([1, 1, 2, 3]))]
        if deep:
            rows = [r for r in rows if not r.startswith(("fitted", "profiled"))] or ["stiff,100,0.075,0.2,,,,"]
        lines = ["name,ei,shaft-mass,head_mass,club,cpm,head-g,shaft-profile"] + rows
        lines, tags = mutate_csv(rng, lines, 1, ["hostile-cell", "hostile-cell", "negative", "perturb",
                                                 "extra-column", "missing-cell", "huge-field", "comment-blank",
                                                 "quoted", "control", "header-drop", "empty", "duplicate-row"])
        if rng.random() < 0.1:
            lines.append(rng.choice(["evil,,,,,,,../../../etc/passwd", "evil,,,,,,,/dev/zero", "evil,,,,nope,,,",
                                     "evil,,,,,,,../outside/victim.txt"]))
            tags.append("hostile-path")
        if rng.random() < 0.05 and lines:
            lines[0] = lines[0].replace("ei", "cmp")
            tags.append("unknown-column")
        data = encode(rng, "\n".join(lines) + "\n", tags)
        if not self._keep(tags):
            return
        case = self.new_case()
        try:
            (case.inp / "shaft.csv").write_text("\n".join(self.bases["profiles"][0]) + "\n")
            path = case.write(rng, "clubs.csv", data, tags)
            self.reader("catalog", lambda: read_catalog(path), tags, case, None)
            if deep:
                speeds = pick(rng, ["38", "40,50"], ["120", "abc"])
                out = self.sweep_out(case, tags)
                argv = ["sweep", "--catalog", str(path), "--head-speed", speeds, "--out", str(out), "--no-progress",
                        "--json", "--modes", rng.choice(["1", "2"])] + (["--force"] if rng.random() < 0.3 else [])
                self.command(case, "sweep --catalog", argv, tags, check=lambda o: check_sweep(out, o, None))
        finally:
            case.close()

    def trials_case(self, deep: bool):
        rng = self.rng
        header = "tmax_nm,tu_s,head_speed_mps,theta_im_rad"
        rows = []
        for _ in range(rng.choice([0, 1, 2, 3])):
            rows.append(f"{89 + rng.uniform(-4, 4):.4f},{0.328 + rng.uniform(-0.02, 0.02):.5f},"
                        f"{40 + rng.uniform(-1.5, 1.5):.3f},{4.712 + rng.uniform(-0.03, 0.03):.4f}")
        kinds = ["hostile-cell", "hostile-cell", "negative", "perturb", "extra-column", "missing-cell", "huge-field",
                 "comment-blank", "quoted", "control", "header-drop", "empty", "duplicate-row"]
        if deep:
            kinds.append("many-rows")     # thousands of valid trials: they plan, so the deep share only
        lines, tags = mutate_csv(rng, [header] + rows, 1, kinds)
        if rng.random() < 0.1 and len(lines) > 1:    # Tu in ms in a column of seconds
            cells = _split(lines[-1])
            if len(cells) == 4:
                try:
                    cells[1] = repr(float(cells[1]) * 1e3)
                    lines[-1] = ",".join(cells)
                    tags.append("ms-as-s")
                except ValueError:
                    pass
        if not deep and set(tags) <= {"perturb", "comment-blank", "negative", "duplicate-row"}:
            # a file the reader takes plans (seconds): the cheap share gets a hostile header or cell instead
            lines, more = mutate_csv(rng, lines, 1, ["hostile-cell", "header-drop", "extra-column", "huge-field"])
            tags += more or ["header-drop"]
            if not more:
                lines[:1] = ["tmax_nm,tu_s,head_speed_mps"]
        data = encode(rng, "\n".join(lines) + "\n", tags)
        if not self._keep(tags):
            return
        case = self.new_case()
        try:
            path = case.write(rng, "trials.csv", data, tags)
            argv = ["plan", "--head-speed", pick(rng, ["40"], ["38", "abc", "-3"]), "--trials", str(path), "--json"]
            if rng.random() < 0.2:
                argv += rng.choice([["--modes", "1"], ["--te", "0.04"], ["--method", "paper"]])
            self.command(case, "plan --trials", argv, tags, check=check_trials)
        finally:
            case.close()

    def compare_case(self):
        rng = self.rng
        case = self.new_case()
        tags = []
        try:
            argv = ["compare", "--head-speed", pick(rng, ["38", "40"], ["0", "abc", "200", "-1", "nan"])]
            for _ in range(rng.choice([1, 1, 2])):
                if rng.random() < 0.7:
                    argv += ["--club", pick(rng, ["paper-ei80", "paper-ei60", "paper-ei100", "driver-R"],
                                            ["nope", "\x1b[31m"], 0.06)]
                else:
                    p = case.write(rng, f"c{len(argv)}.toml", b'ei = 80.0\nshaft_mass = 0.075\nhead_mass = 0.2\n'
                                   if rng.random() < 0.7 else b"\xff\xfe\x00junk", tags)
                    argv += ["--club-file", str(p)]
            if rng.random() < 0.5:
                argv.append("--json")
            if rng.random() < 0.5:
                out = case.out / "cmp"
                r = rng.random()
                if r < 0.3:
                    out.mkdir()
                    target = out / "compare.csv"
                    rr = rng.random()
                    if rr < 0.35:
                        os.mkfifo(target)
                        tags.append("compare.csv fifo")
                    elif rr < 0.7:
                        os.symlink(self.root / "outside" / "victim.txt", target)
                        tags.append("compare.csv symlink out")
                    else:
                        os.symlink(self.root / "outside" / "new.csv", target)
                        tags.append("compare.csv dangling symlink")
                elif r < 0.4:
                    out.write_text("a file")
                    tags.append("out is a file")
                elif r < 0.5:
                    os.symlink(self.root / "outside" / "nowhere-dir", out)
                    tags.append("out dangling symlink")
                argv += ["--out", str(out)]
            argv += ["--modes", rng.choice(["1", "2"])]
            self.command(case, "compare", argv, tags, check=lambda o: check_compare(argv, o))
        finally:
            case.close()

    def sweep_out(self, case: Case, tags: list[str]) -> Path:
        """A sweep's --out: fresh, or a reused folder (another sweep's), or hostile."""
        rng = self.rng
        r = rng.random()
        if r < 0.35:
            out = self.root / "sweeps" / f"reuse-{rng.randrange(3)}"
            tags.append("reused folder")
            case.allowed.append(out)
            return out
        out = case.out / "sw"
        if r < 0.45:
            out.mkdir()
            os.symlink(self.root / "outside" / "victim.txt", out / "results.csv")
            tags.append("results.csv symlink out")
        elif r < 0.52:
            out.mkdir()
            os.symlink(self.root / "outside" / "victim-dir", out / "chunks")
            tags.append("chunks symlink out")
        elif r < 0.57:
            out.mkdir()
            os.symlink(self.root / "outside" / "victim.txt", out / "sweep.json")
            tags.append("sweep.json symlink out")
        elif r < 0.62:
            out.write_text("a file")
            tags.append("out is a file")
        elif r < 0.67:
            os.symlink(self.root / "outside" / "nowhere-dir", out)
            tags.append("out dangling symlink")
        elif r < 0.70:
            os.mkfifo(out)
            tags.append("out is a fifo")
        return out

    def sweep_case(self):
        rng = self.rng
        case = self.new_case()
        tags = []
        try:
            out = self.sweep_out(case, tags)
            tmax = sorted(set(pick(rng, ["60", "80", "90", "120", "3000"], ["0", "-5", "nan", "1e300"], 0.06)
                              for _ in range(rng.choice([1, 2]))), key=float)
            tus = sorted(set(pick(rng, ["0.3", "0.25", "0.35"], ["0", "5", "-0.1"], 0.06)
                             for _ in range(rng.choice([1, 2]))), key=float)
            if rng.random() < 0.8:
                argv = ["sweep", "--grid", "tmax=" + ",".join(tmax), "--grid", "tu=" + ",".join(tus)]
                expected = (tmax, tus)
            else:
                argv = ["sweep", "--lhs", pick(rng, ["2", "3"], ["0", "-1", "x"]), "--range",
                        pick(rng, ["tmax=60:90"], ["tmax=90:60", "tmax=nan:1"]), "--range", "tu=0.25:0.35",
                        "--seed", pick(rng, ["0", "1"], ["x", "-1"])]
                expected = None
            argv += ["--end-time", pick(rng, ["0.5", "0.6", "0.45"], ["0", "-1", "1e9"], 0.06), "--out", str(out),
                     "--no-progress"]
            if rng.random() < 0.7:
                argv.append("--json")
            if rng.random() < 0.3:
                argv.append("--force")
            if rng.random() < 0.2:
                argv += rng.choice([["--modes", "1"], ["--rigid", "--release", "0.2"], ["--chunk-size", "1"],
                                    ["--chunk-size", "0"], ["--release", "0.2"], ["--ei", "60"], ["--dt", "0.001"]])
            tags.append("sweep")
            self.command(case, "sweep", argv, tags, check=lambda o: check_sweep(out, o, expected))
        finally:
            case.close()

    def concurrent_sweep_case(self):
        """Two writers into one folder (item 3): a subprocess sweep A and this process's sweep B together."""
        case = self.new_case()
        try:
            out = case.out / "two"
            env = dict(os.environ)
            a = ["sweep", "--grid", "tmax=60:140:2", "--grid", "tu=0.25:0.35:0.01", "--end-time", "0.6", "--out",
                 str(out), "--no-progress", "--chunk-size", "20"]
            proc = subprocess.Popen([sys.executable, "-m", "flexswing", *a], env=env, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE, text=True)
            deadline = time.time() + 60
            while not (out / "sweep.json").exists() and proc.poll() is None and time.time() < deadline:
                time.sleep(0.05)
            b = ["sweep", "--grid", "tmax=70,80", "--grid", "tu=0.3", "--end-time", "0.6", "--out", str(out),
                 "--no-progress", "--force"]
            outcome, code, _, err = run_main(b, HANG_S)
            a_err = proc.communicate(timeout=300)[1]
            self.inputs += 2
            reason = None
            if code == 0 and proc.returncode == 0:
                reason = "two writers in one --out both succeeded"
            if reason is None and (out / "sweep.json").exists():
                reason = check_sweep_folder(out)
            self.record("sweep (two writers)", outcome if outcome != "exit 0" or reason is None else outcome, b,
                        (err or a_err).strip().splitlines()[0] if (err or a_err).strip() else "", ["two-writers"],
                        reason)
        finally:
            case.close()

    def swinger_case(self, deep: bool):
        """A swinger file (issue 24's TOML beside club files), mutated: its reader, then plan or simulate."""
        from flexswing.clubs import swingerfiles
        rng = self.rng
        preset = rng.choice(["robot", "slow", "average", "fast"])
        lines = swingerfiles.swinger_preset_path(preset).read_text().splitlines()
        tags = [f"swinger {preset}"]
        for _ in range(rng.choice([0, 1, 1, 2])):
            kind = rng.choice(["value", "nan", "unknown", "type", "family", "kind", "robot", "robot-key", "syntax",
                               "control-name", "huge", "drop", "dup"])
            keyed = [i for i, ln in enumerate(lines) if "=" in ln and not ln.lstrip().startswith("#")]
            i = rng.choice(keyed) if keyed else 0
            key = lines[i].split("=")[0].strip() if keyed else "x"
            if kind == "value":
                lines[i] = f"{key} = {rng.choice(['0', '-5', '1e300', '5e-324', '0.5', '250', '1e6', '0.0001'])}"
            elif kind == "nan":
                lines[i] = f"{key} = {rng.choice(['nan', 'inf', '-inf'])}"
            elif kind == "unknown":
                lines.insert(0, rng.choice(["colour = 'red'", "peak_torque = 100", "arm_length_m = 0.5"]))
            elif kind == "type":
                lines[i] = key + " = " + rng.choice(["true", "[1, 2]", "{a = 1}", "1979-05-27", '"250"', "1"])
            elif kind == "family":
                lines.insert(0, "family = " + json.dumps(rng.choice(["two-step", "two_step", "trapezoid", "three-step",
                                                                     "", "TRAPEZOID"])))
            elif kind == "kind":
                lines.insert(0, "kind = " + json.dumps(rng.choice(["golfer", "robot", "human", ""])))
            elif kind == "robot":
                lines.insert(0, rng.choice(["robot = 5", "robot = 'paper'", "robot = [1, 2]"]))
            elif kind == "robot-key":
                lines += ["[robot]" if "[robot]" not in lines else "",
                          rng.choice(["arm_length_m = -1", "arm_mass_kg = 0", "wrist = 3", "grip_length_m = 1e9",
                                      "plane_tilt_rad = 4", "arm_inertia_kgm2 = nan"])]
            elif kind == "syntax":
                lines.insert(rng.randrange(len(lines) + 1), rng.choice(["= 3", "x = ", "[[", "a = 'open", "\x00"]))
            elif kind == "control-name":
                lines = [ln for ln in lines if not ln.startswith("name")]
                lines.insert(0, "name = " + json.dumps(rng.choice(["\x1b[31mred\x1b[0m", "a\u202eb", "bell\x07"])))
            elif kind == "huge":
                lines.insert(0, "description = " + json.dumps("d" * rng.choice([10_000, 200_000])))
            elif kind == "drop":
                del lines[i]
            elif kind == "dup":
                lines.append(lines[i])
            tags.append(kind)
        data = encode(rng, "\n".join(lines) + "\n", tags)
        if not self._keep(tags):
            return
        case = self.new_case()
        try:
            path = case.write(rng, "swinger.toml", data, tags)
            self.reader("swinger", lambda: swingerfiles.read_swinger_file(path), tags, case, None)
            if deep:
                if rng.random() < 0.5:
                    argv = ["plan", "--swinger", str(path), "--club", "driver-R", "--head-speed",
                            pick(rng, ["30", "35"], ["60", "0"]), "--no-progress"]
                else:
                    argv = ["simulate", "--swinger", str(path), "--tmax", pick(rng, ["40", "60"], ["1e4", "-1"]),
                            "--end-time", "0.6"]
                if rng.random() < 0.6:
                    argv.append("--json")
                self.command(case, f"{argv[0]} --swinger", argv, tags)
        finally:
            case.close()

    def fit_case(self):
        """``flexswing fit`` into a fresh, reused or hostile folder, with a small grid and a swinger or a bad one."""
        rng = self.rng
        case = self.new_case()
        tags = ["fit"]
        try:
            out = self.sweep_out(case, tags)
            if rng.random() < 0.15 and not os.path.lexists(out):
                out.mkdir()
                name = rng.choice(["fit.csv", "fit.png", "fit.json", "fit.parquet"])
                os.symlink(self.root / "outside" / "victim.txt", out / name)
                tags.append(f"{name} symlink out")
            heads = pick(rng, ["195", "195,205", "190:200:10"], ["0", "-5", "190:200:0", "nan", "200:190:5", "1e9"], 0.1)
            eis = pick(rng, ["60", "60,90"], ["0", "-1", "abc", "60:90:-5"], 0.1)
            argv = ["fit", "--club", "driver-R", "--head-g", heads, "--ei", eis, "--out", str(out), "--no-progress"]
            for _ in range(rng.choice([0, 1, 1, 2])):
                r = rng.random()
                if r < 0.75:
                    argv += ["--swinger", pick(rng, ["slow", "average", "fast", "robot"], ["nosuch", ""], 0.1)]
                else:
                    p = case.write(rng, f"s{len(argv)}.toml", b'name = "weak"\npeak_torque_nm = 3.0\n'
                                   if rng.random() < 0.6 else b"\xff\xfe\x00junk", tags)
                    argv += ["--swinger", str(p)]
            if rng.random() < 0.5:
                argv.append("--json")
            if rng.random() < 0.3:
                argv.append("--force")
            if rng.random() < 0.2:
                argv += rng.choice([["--modes", "1"], ["--chunk-size", "1"], ["--chunk-size", "0"],
                                    ["--shaft-model", "linear"], ["--cor", "0.7"], ["--cor", "2"]])
            self.command(case, "fit", argv, tags, check=lambda o: check_fit(out, argv))
        finally:
            case.close()

    def new_case(self) -> Case:
        self.index += 1
        return Case(self.root, self.index, plain=bool(self.skip_tags & {"fifo", "device"}))

    # (surface, files read by their reader at 5,200 inputs, of them also run through main); a deep case
    # is two inputs, the file and its command line; the command-line surfaces are all deep
    PLAN = (("profile", 1500, 20), ("toml", 1100, 25), ("measured", 1200, 15), ("catalog", 500, 20),
            ("trials", 450, 15), ("preset-save", 10, 10), ("compare", 30, 30), ("sweep", 120, 120),
            ("swinger", 400, 40), ("fit", 40, 40))

    def warm_up(self):
        """One valid run of each costly command, uncounted: kernels compile on first use (minutes), not a hang."""
        tmp = self.root / "warm"
        tmp.mkdir()
        (tmp / "p.csv").write_text("\n".join(self.bases["profiles"][0]) + "\n")
        (tmp / "m.csv").write_text("\n".join(self.bases["measured_light"]) + "\n")
        (tmp / "t.csv").write_text("tmax_nm,tu_s,head_speed_mps,theta_im_rad\n")
        (tmp / "c.csv").write_text("name,ei\nstiff,100\n")
        for argv in (["club", "--shaft-profile", str(tmp / "p.csv"), "--json"],
                     ["identify", "--measured", str(tmp / "m.csv"), "--json", "--fit", "ei"],
                     ["plan", "--head-speed", "40", "--trials", str(tmp / "t.csv"), "--json"],
                     ["compare", "--club", "paper-ei80", "--head-speed", "38", "--modes", "1"],
                     ["sweep", "--grid", "tmax=80", "--grid", "tu=0.3", "--end-time", "0.5", "--out",
                      str(tmp / "s"), "--no-progress"],
                     ["sweep", "--catalog", str(tmp / "c.csv"), "--head-speed", "38", "--out", str(tmp / "k"),
                      "--no-progress", "--modes", "1"]):
            run_main(argv, 1e6)
        shutil.rmtree(tmp, ignore_errors=True)

    def run(self, cases: int, concurrent: int = 2):
        """About ``cases`` inputs (files and command lines), spread over the surfaces with the costly ones rare."""
        scale = cases / 5200
        work = []
        for name, n, deep in self.PLAN:
            n, deep = max(1, round(n * scale)), max(1, round(deep * scale))
            work += [(name, k < deep) for k in range(max(n, deep))]
        self.rng.shuffle(work)
        if self.log:
            self.log("warming up (kernels compile on first use) ...", file=sys.stderr)
        self.warm_up()
        t0 = time.time()
        for k, (name, deep) in enumerate(work):
            try:
                self.one(name, deep)
            except Exception:   # noqa: BLE001 - the fuzzer's own fault: shown, not counted as the package's
                self.counts["fuzzer's own error"][name] += 1
                self.examples["fuzzer's own error"].append((name, traceback.format_exc()[-300:]))
            if self.log and (k + 1) % 250 == 0:
                self.log(f"... {k + 1}/{len(work)} cases, {self.inputs} inputs, {time.time() - t0:.0f} s",
                         file=sys.stderr)
        for _ in range(concurrent if self.only_tags is None else 0):
            self.concurrent_sweep_case()

    def one(self, name: str, deep: bool):
        """One case of a surface (``deep``: its file also runs through main)."""
        cases = {"profile": self.profile_case, "toml": self.toml_case, "measured": self.measured_case,
                 "catalog": self.catalog_case, "trials": self.trials_case, "swinger": self.swinger_case}
        if name in cases:
            cases[name](deep)
        elif self.only_tags is None:   # the command-line surfaces have no file to filter by its mutations
            {"preset-save": self.preset_save_case, "compare": self.compare_case, "sweep": self.sweep_case,
             "fit": self.fit_case}[name]()

    def defects(self) -> collections.Counter:
        total = collections.Counter()
        for c in self.counts.values():
            for cls in DEFECTS:
                total[cls] += c[cls]
        return total

    def report(self) -> str:
        classes = ["exit 0", "exit 1", "exit 2", "read", "refused", *DEFECTS]
        others = sorted({k for c in self.counts.values() for k in c} - set(classes))
        classes += others
        width = max(len(s) for s in self.counts) + 2
        lines = [f"{self.inputs} inputs (files and command lines)", f"{'surface':<{width}}" +
                 "".join(f"{c:>14s}" for c in classes)]
        for s in sorted(self.counts):
            lines.append(f"{s:<{width}}" + "".join(f"{self.counts[s][c]:>14d}" for c in classes))
        tot = collections.Counter()
        for c in self.counts.values():
            tot.update(c)
        lines.append(f"{'total':<{width}}" + "".join(f"{tot[c]:>14d}" for c in classes))
        lines.append("seconds: " + ", ".join(f"{s} {t:.0f}" for s, t in sorted(self.seconds.items())))
        if self.reasons:
            lines.append("inconsistent successes by reason:")
            for (s, r), n in sorted(self.reasons.items(), key=lambda kv: -kv[1]):
                lines.append(f"  {n:5d}  {s}: {r}")
        if self.groups:
            lines.append("defects by class, surface and cause (count, then the first example):")
            for (cls, surface, cause), (n, (tags, argv, first)) in sorted(self.groups.items(),
                                                                         key=lambda kv: (kv[0][0], -kv[1][0])):
                lines.append(f"  {n:5d}  {cls} | {surface} | {cause}")
                lines.append(f"         tags={tags}")
                lines.append(f"         argv={argv!r}")
                lines.append(f"         stderr: {first!r}")
        for surface, trace in self.examples["fuzzer's own error"][:3]:
            lines.append(f"the fuzzer's own error in a {surface} case: {trace}")
        return "\n".join(lines)


# --- checks of a successful command's answer ---------------------------------------------------------
BLOCKING_TAGS = ("fifo", "device", "save-fifo", "compare.csv fifo", "out is a fifo", "many-rows")


def cause_of(cls: str, tags: list[str], first: str) -> str:
    """A defect's likely cause, for grouping: the blocking input it had, else the error's last words."""
    if cls == "hang":
        return next((f"input: {t}" for t in BLOCKING_TAGS if t in tags), "no blocking input (slow or spinning)")
    if cls == "traceback":
        return first[:100]
    return first.split(":")[-1].strip()[:80] if first else "(no message)"


def check_identify(out: str) -> str | None:
    rep = json.loads(out)
    for key in rep.get("fitted", []):
        v = rep.get(key)
        if v is not None and not _finite_pos(v):
            return f"identified {key} not finite and positive"
    if NAN.search(str(rep.get("message", ""))):
        return "'nan' in the identification's message"
    return None


def check_trials(out: str) -> str | None:
    rep = json.loads(out)
    if not (_finite_pos(rep.get("next_tmax_nm")) and _finite_pos(rep.get("next_tu_s"))):
        return "next trial's torque not finite and positive"
    cmd = rep["commanded_speed_mps"]
    mp = rep.get("model_plan") or {}
    if mp and not rep.get("limited") and not (_finite_pos(mp.get("head_speed_mps"))
                                             and abs(mp["head_speed_mps"] / cmd - 1) <= 5e-4):
        return "model plan misses its commanded head speed (0.05 %)"
    if rep.get("status") == "converged":
        last = rep["trials"][-1]
        if abs(last["head_speed_mps"] / cmd - 1) > rep["hv_tolerance"] * (1 + 1e-9):
            return "converged on a trial beyond its Hv tolerance"
    return None


def check_compare(argv: list[str], out: str) -> str | None:
    if "--json" not in argv:
        return None
    rows = json.loads(out)
    hs = float(argv[argv.index("--head-speed") + 1])
    for r in rows:
        if r.get("status") != "ok":
            continue
        hv = r.get("hv [m/s]")
        if not (_finite_pos(hv) and abs(hv / hs - 1) <= 5e-4):
            return "compare: a plan misses its commanded head speed (0.05 %)"
        if not _finite_pos(r.get("tmax [N m]")) or not _finite_pos(r.get("tu [ms]")):
            return "compare: a torque not finite and positive"
    if "--out" in argv:
        p = Path(argv[argv.index("--out") + 1]) / "compare.csv"
        if not p.is_file() or p.is_symlink():
            return "compare: exit 0 without DIR/compare.csv"
        import csv
        with open(p, newline="") as fh:
            if len(list(csv.reader(fh))) != len(rows) + 1:
                return "compare: compare.csv does not hold the table"
    return None


def check_sweep_folder(out: Path, expected=None) -> str | None:
    import pandas as pd
    man = json.loads((out / "sweep.json").read_text())
    if man.get("status") != "complete":
        return "sweep: exit 0 with sweep.json not complete"
    df = pd.read_parquet(out / "results.parquet")
    if len(df) != man.get("rows"):
        return "sweep: sweep.json's rows differ from results.parquet"
    csv_rows_ = pd.read_csv(out / "results.csv")
    if len(csv_rows_) != len(df):
        return "sweep: results.csv and results.parquet differ"
    if list(df.columns) != list(man.get("columns", df.columns)):
        return "sweep: sweep.json's columns differ from the results'"
    if expected is not None and "tmax_nm" in df:
        tmax, tus = expected
        if sorted(set(df["tmax_nm"].round(12))) != sorted({round(float(v), 12) for v in tmax}) or \
                sorted(set(df["tu_s"].round(12))) != sorted({round(float(v), 12) for v in tus}):
            return "sweep: the results are not the sweep asked for"
    if "status" in df and "head_speed_mps" in df:
        imp = df[df["status"] == "impact"]
        if not imp["head_speed_mps"].map(lambda v: math.isfinite(v) and v > 0).all():
            return "sweep: an impact without a finite Hv"
        if "max_tip_deflection_m" in df and "warnings" in df:
            wild = imp[(imp["max_tip_deflection_m"].abs() > 0.15) & (imp["warnings"].fillna("") == "")]
            if len(wild):
                return "sweep: a swing beyond validity reported as a plain impact"
    if "e_hv_percent" in df:
        ok = df[df["status"] == "ok"]
        if not ok["e_hv_percent"].map(lambda v: math.isfinite(v) and abs(v) <= 0.05 + 1e-9).all():
            return "sweep --catalog: an ok plan misses its head speed (0.05 %)"
    return None


def check_fit(out: Path, argv: list[str]) -> str | None:
    """A fit that exits 0: its files there and consistent, one row per club and swinger, the optimum in its rows."""
    import pandas as pd
    for name in ("fit.parquet", "fit.csv", "fit.json", "fit.png", "sweep.json"):
        if not (out / name).is_file() or (out / name).is_symlink():
            return f"fit: exit 0 without DIR/{name}"
    df = pd.read_parquet(out / "fit.parquet")
    summary = json.loads((out / "fit.json").read_text())
    clubs = 1
    for values in summary["axes"].values():
        clubs *= len(values)
    if len(df) != clubs * len(summary["swingers"]) or len(pd.read_csv(out / "fit.csv")) != len(df):
        return "fit: the rows are not one per club and swinger"
    for o in summary["optima"]:
        ok = df[(df["swinger"] == o["swinger"]) & (df["status"] == "ok")]
        if o["optimum"] is None:
            if len(ok):
                return "fit: a swinger with planned clubs has no optimum"
        elif not math.isclose(o["optimum"]["ball_speed_mps"], ok["ball_speed_mps"].max(), rel_tol=1e-12):
            return "fit: the optimum is not the best planned row"
    return None


def check_sweep(out: Path, stdout: str, expected) -> str | None:
    if not (out / "sweep.json").is_file():
        return "sweep: exit 0 without sweep.json"
    return check_sweep_folder(out, expected)


def fuzz(cases: int, seed: int, only_tags=None, concurrent: int = 2, log=print, skip_tags=frozenset()) -> Fuzzer:
    """Run about ``cases`` inputs in a temporary folder; the Fuzzer holds the counts.

    ``only_tags``: run only the generated files with one of these mutations (``skip_tags``: none of these);
    the others are drawn (the same random stream) and not run.
    """
    root = Path(tempfile.mkdtemp(prefix="flexswing-fuzz-"))
    cwd = os.getcwd()
    try:
        os.chdir(root)    # a relative write lands here, where the snapshots see it
        f = Fuzzer(root, seed, only_tags, log, frozenset(skip_tags))
        f.run(cases, concurrent)
        return f
    finally:
        os.chdir(cwd)
        shutil.rmtree(root, ignore_errors=True)


def _main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=5200, help="about this many inputs (files and command lines)")
    ap.add_argument("--seed", type=int, default=20)
    ap.add_argument("--concurrent", type=int, default=2, help="two-writer sweep cases (subprocesses), default 2")
    ap.add_argument("--verbose", action="store_true", help="one line per command on stderr")
    a = ap.parse_args()
    global VERBOSE
    VERBOSE = a.verbose
    t0 = time.time()
    f = fuzz(a.cases, a.seed, concurrent=a.concurrent)
    print(f.report())
    print(f"{time.time() - t0:.0f} s, seed {a.seed}")
    return 1 if sum(f.defects().values()) else 0


if __name__ == "__main__":
    sys.exit(_main())
