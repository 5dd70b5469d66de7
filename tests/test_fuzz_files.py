"""scripts/fuzz_files.py, the hostile-files fuzzer of issue 20, run small: its core on some 50 to 100 cases.

The classes already fixed on main (a traceback or a hang from a binary, UTF-16, BOM or huge-field file, a table
of too many rows, near-duplicate profile stations: items 1, 6 and 11) must count 0, and so must every
class of defect in a whole run (items 2, 3, 7, 9, 10 and 12 landed too).
"""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow   # fuzzing: a minute or two

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "fuzz_files.py"


def _script():
    spec = importlib.util.spec_from_file_location("fuzz_files", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("fuzz_files", module)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def script():
    return _script()


def test_binary_utf16_huge_and_near_duplicate_files_give_no_traceback_or_hang(script):
    f = script.fuzz(400, seed=7, only_tags=script.FIXED_TAGS, skip_tags=script.OPEN_TAGS, concurrent=0, log=None)
    defects = f.defects()
    ran = sum(sum(c.values()) for c in f.counts.values())
    assert ran >= 40, f.report()
    assert defects["traceback"] == 0 and defects["hang"] == 0 and defects["not one line"] == 0, f.report()
    unordered = [r for (_, r) in f.reasons if "frequencies" in r or "stations" in r]
    assert not unordered, f.report()   # item 1: a near-duplicate station never wrecks the modes


def test_no_defect_of_any_class(script):
    f = script.fuzz(150, seed=11, concurrent=1, log=None)
    assert sum(f.defects().values()) == 0, f.report()
