"""The batched loop's entry points, one per mode count, are generated into kernels.py (moved unchanged from test_batch.py)."""

from __future__ import annotations

from flexswing.core import kernels as BK


def test_the_batched_entry_points_are_generated():
    """One entry point per mode count, written by flexswing.core.kernel_entries, not by hand."""
    from pathlib import Path

    from flexswing.core import kernel_entries

    text = Path(BK.__file__).read_text()
    assert kernel_entries.generated(text) == text, "run: python src/flexswing/core/kernel_entries.py"
    assert sorted(BK.BATCH_LOOPS) == list(kernel_entries.MODE_COUNTS)


def test_a_hand_edit_of_the_region_is_seen():
    """Regenerating restores a region that was edited by hand, so the check above can fail."""
    from pathlib import Path

    from flexswing.core import kernel_entries

    text = Path(BK.__file__).read_text()
    begin = text.index(kernel_entries.BEGIN)
    edited = text[:begin + len(kernel_entries.BEGIN)] + "# edited by hand\n" + text[begin + len(kernel_entries.BEGIN):]
    assert kernel_entries.generated(edited) != edited
    assert kernel_entries.generated(edited) == text
