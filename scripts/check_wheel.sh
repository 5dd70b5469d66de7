#!/usr/bin/env bash
# Install flexswing as users will: a wheel built from the repository into a fresh virtual
# environment (not editable), from a folder outside the checkout, with the package folder
# read-only (numba's kernel cache then falls back to the user cache directory), and run
# a swing, a preset club and a plan there. Used once by .ci/run.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d)"
trap 'chmod -R u+w "$work" 2>/dev/null; rm -rf "$work"' EXIT
python3 -m pip wheel --no-deps -q -w "$work/dist" "$root"
python3 -m venv "$work/venv"
"$work/venv/bin/python" -m pip install -q "$work"/dist/flexswing-*.whl
site="$("$work/venv/bin/python" -c 'import flexswing, pathlib; print(pathlib.Path(flexswing.__file__).parent)')"
case "$site" in "$root"*) echo "check_wheel: imported the checkout, not the wheel: $site" >&2; exit 1;; esac
# Read-only as an unprivileged user sees it; root ignores permissions, so the package's
# __pycache__ is also made a plain file: numba cannot cache next to the source either way.
for d in "$site" "$site/core"; do rm -rf "$d/__pycache__" && touch "$d/__pycache__"; done   # core/: kernels.py
chmod -R a-w "$site"
cd "$work"
unset NUMBA_CACHE_DIR
export HOME="$work/home" XDG_CACHE_HOME="$work/home/.cache"   # numba falls back to the user cache here
mkdir -p "$HOME"
"$work/venv/bin/flexswing" simulate --json > swing.json
"$work/venv/bin/python" -c 'import json; d = json.load(open("swing.json")); assert d["status"] == "impact", d'
# That first swing ran interpreted while a background process compiled the kernels into the
# user cache (flexswing.simulator.compiled): wait for it, then the kernels must be there.
"$work/venv/bin/python" - <<'PY'
import time
from flexswing.simulator import compiled
t0 = time.time()
while compiled.compiling_in_background() and time.time() - t0 < 900:
    time.sleep(1)
assert compiled.cached(), "the background compile left the kernels out of the cache"
PY
"$work/venv/bin/flexswing" plan --head-speed 40 --json > plan.json
"$work/venv/bin/python" -c 'import json; d = json.load(open("plan.json")); print("check_wheel: plan", d.get("tmax_nm"), d.get("tu_s"))'
"$work/venv/bin/flexswing" club --club driver-R-profile --json > club.json
"$work/venv/bin/python" -c 'import json; d = json.load(open("club.json")); assert abs(d["frequency_cpm"] - 245) < 1e-6, d'
"$work/venv/bin/flexswing" club --list > presets.txt && grep -q "driver-X" presets.txt
"$work/venv/bin/flexswing" view --no-progress --out viewer.html > /dev/null   # its page template is package data
grep -q 'id="swing-data"' viewer.html
cached="$(find "$work/home/.cache" -name '*.nbi' | wc -l)"
test "$cached" -gt 0
echo "check_wheel: the wheel installs and runs outside the checkout; package read-only, $cached kernels cached in the user cache"
