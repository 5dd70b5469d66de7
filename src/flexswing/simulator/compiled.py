"""Which kernels run now: the compiled ones, or, while they compile for the first time, the same code interpreted.

numba compiles :mod:`flexswing.core.kernels` on first use and caches the machine code on disk;
on an empty cache the first swing would wait some 25 s for it. Instead, the first single
swing of an installation starts the compile in a background process
(``python -m flexswing.simulator.warmup``, which fills numba's cache) and runs that swing on the
*same* kernel code interpreted by Python: the kernels' ``py_func``, rebound so that they
call one another uncompiled. It takes about a tenth of a second and gives the compiled
code's numbers (both are IEEE double arithmetic in the same order, with the same libm;
tests/test_compiled.py checks the reference swings to 1e-12).

Only a short swing runs interpreted (``PreparedSwing`` estimates its compiled cost; an
interpreted step costs some 400 compiled ones). A long swing and the work of many swings
(planners, batches, sweeps) wait for the background compile instead, or compile in this
process when none runs (or one has held its lock for over MAX_COMPILE_S: hung). Once the
compile has finished, every call takes the compiled kernels, loaded from the cache.

``FLEXSWING_BACKGROUND_COMPILE=0`` turns the background compile off (every first use then
compiles in its process, as numba does by itself). Nothing here changes a result.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
import types
import warnings
from pathlib import Path

import numpy as np

from flexswing.core import kernels as K

# The kernels a single swing (simulate) needs; the background compile makes each of them.
# (exactly those the base case compiles: tests/test_compiled.py checks that the background
# compile leaves each in the cache, or every process would take the cache for empty)
SINGLE_SWING_KERNELS = ("run_protocol", "history_columns", "energies", "head_kinematics_call", "mass_matrix_and_forces")
LOCK_NAME = "flexswing-compile.lock"
# A background compile still under way after this long is taken for hung: nothing waits for
# it any more, and each process compiles what it needs itself (as numba does by itself).
MAX_COMPILE_S = 900.0

_state = {"ready": False, "process": None, "started": 0.0, "announced": False, "twin": None}


def _dispatchers() -> dict:
    from numba.core.registry import CPUDispatcher

    return {name: v for name, v in vars(K).items() if isinstance(v, CPUDispatcher)}


def cache_directory() -> Path | None:
    """numba's cache directory for the kernels (in the package, or the user's cache when that is read-only)."""
    try:
        return Path(K.run_protocol._cache._cache_path)
    except Exception:   # numba's cache layout is private: no background compile rather than a failure
        return None


def cached(names=SINGLE_SWING_KERNELS) -> bool:
    """Whether numba's cache holds compiled code of each of these kernels for this very source.

    Reads each kernel's cache index as numba does: an index written for another version of
    kernels.py (another source stamp) counts as empty.
    """
    try:
        return all(len(getattr(K, name)._cache._cache_file._load_index()) > 0 for name in names)
    except Exception:   # numba's cache layout is private: take the cache for empty (compile as numba would)
        return False


def _jit_disabled() -> bool:
    from numba.core import config

    return bool(config.DISABLE_JIT)


def _background_allowed() -> bool:
    return os.environ.get("FLEXSWING_BACKGROUND_COMPILE", "1") != "0" and cache_directory() is not None


def interpreted_kernels() -> types.SimpleNamespace:
    """The kernels' own Python functions, rebound to call one another uncompiled (same names as kernels)."""
    if _state["twin"] is None:
        names = vars(K)
        space = dict(names)
        for name, dispatcher in _dispatchers().items():
            f = dispatcher.py_func
            space[name] = types.FunctionType(f.__code__, space, name, f.__defaults__, f.__closure__)
        _state["twin"] = types.SimpleNamespace(**space)
    return _state["twin"]


def _lock_is_held(where: Path) -> bool:
    """Whether a background compile (of any process) holds the lock in the cache directory, and not for too long."""
    try:
        import fcntl
    except ImportError:
        return False
    path = where / LOCK_NAME
    if not path.exists():
        return False
    with open(path, "a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return time.time() - path.stat().st_mtime < MAX_COMPILE_S   # (the holder writes the lock when it starts)
        fcntl.flock(handle, fcntl.LOCK_UN)
    return False


def _wait_for_lock(where: Path) -> None:
    """Wait until no background compile holds the lock (or it has been held MAX_COMPILE_S)."""
    try:
        import fcntl
    except ImportError:
        return
    with open(where / LOCK_NAME, "a") as handle:
        while True:
            try:
                fcntl.flock(handle, fcntl.LOCK_SH | fcntl.LOCK_NB)
            except OSError:
                if not _lock_is_held(where):
                    return
                time.sleep(0.2)
                continue
            fcntl.flock(handle, fcntl.LOCK_UN)
            return


def _start_background_compile() -> None:
    where = cache_directory()
    if _state["process"] is not None or where is None:
        return
    try:
        where.mkdir(parents=True, exist_ok=True)
        package_root = str(Path(__file__).resolve().parents[2])   # the same flexswing, however it was found
        path = os.pathsep.join([package_root] + [p for p in [os.environ.get("PYTHONPATH")] if p])
        _state["started"] = time.time()
        _state["process"] = subprocess.Popen(
            [sys.executable, "-m", "flexswing.simulator.warmup"], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, start_new_session=True, env={**os.environ, "FLEXSWING_BACKGROUND_COMPILE": "0", "PYTHONPATH": path})
    except OSError:
        _state["process"] = None


def _announce(text: str) -> None:
    """Say it once, on stderr when that is a terminal (scripts and pipes get clean output)."""
    if not _state["announced"] and sys.stderr.isatty():
        _state["announced"] = True
        print(f"flexswing: {text}", file=sys.stderr, flush=True)


def compiling_in_background() -> bool:
    """Whether a background compile is under way (this process's, or another's holding the lock)."""
    process = _state["process"]
    if process is not None and process.poll() is None and time.time() - _state["started"] < MAX_COMPILE_S:
        return True
    where = cache_directory()
    return where is not None and _lock_is_held(where)


def kernels(single_swing: bool = False):
    """The kernel namespace to call now: :mod:`flexswing.core.kernels` or, for one swing during the first compile, its twin.

    ``single_swing`` True is for the work of one swing (simulate and its read-outs): on an
    empty cache it starts the background compile and returns the interpreted twin. Otherwise
    a background compile under way is waited for, and the compiled kernels are returned.
    """
    if _state["ready"] or _jit_disabled():
        return K
    if cached() and not compiling_in_background():
        _state["ready"] = True
        return K
    if not _background_allowed():
        _state["ready"] = True
        return K
    if single_swing:
        if _state["process"] is None and not compiling_in_background():
            _start_background_compile()
        if compiling_in_background():
            _announce("compiling the numerical kernels for this installation in the background (once, some 30 s); "
                      "until then single swings run interpreted (same results, about 0.1 s each)")
            return interpreted_kernels()
        _state["ready"] = True     # the compile ended (or could not start): compile here what is missing
        return K
    if compiling_in_background():
        _announce("waiting for the numerical kernels to finish compiling (once per installation) ...")
        process = _state["process"]
        if process is not None:
            try:
                process.wait(timeout=max(MAX_COMPILE_S - (time.time() - _state["started"]), 0.0))
            except subprocess.TimeoutExpired:
                pass      # hung: compile here what is needed
        where = cache_directory()
        if where is not None:
            _wait_for_lock(where)
    _state["ready"] = True
    return K


class CompileNotice(UserWarning):
    """A kernel is about to compile in this process (a new signature, none in numba's cache): a wait of
    some 30 s, once per installation, said once per process (the first DOP853 swing from Python was silent)."""


def _compiles_here(dispatcher, args) -> bool:
    """Whether calling ``dispatcher`` with ``args`` compiles it now: the call's signature is neither
    loaded in this process nor in numba's cache (or there is no cache)."""
    try:
        signature = tuple(dispatcher.typeof_pyval(a) for a in args)
        if signature in dispatcher.overloads:
            return False
        index = getattr(dispatcher._cache, "_cache_file", None)
        return index is None or all(key[0] != signature for key in index._load_index())
    except Exception:   # numba's cache layout is private: say nothing rather than fail
        return False


def _notice_compile(name: str, args) -> None:
    """Say once per process, as a :class:`CompileNotice` warning, that kernel ``name`` compiles now.

    Checked once per kernel and kind of argument (the Python types: a DOP853 swing passes its
    coefficients where RK4 passes None), so the signature is typed only on a first call.
    """
    if _state.get("compile_noticed"):
        return
    seen = _state.setdefault("kinds_seen", set())
    kind = (name, tuple(type(a) for a in args))
    if kind in seen or _jit_disabled():
        return
    seen.add(kind)
    if _compiles_here(getattr(K, name), args):
        _state["compile_noticed"] = True
        warnings.warn(f"flexswing: compiling the numerical kernel {name} for this kind of swing (once per "
                      "installation, some 30 s) ...", CompileNotice, stacklevel=3)


def call(name: str, *args, single_swing: bool = False):
    """Call the kernel ``name`` from :func:`kernels`; an interpreted call that fails is rerun compiled.

    The interpreted twin runs with numpy's floating-point warnings silenced (compiled code
    raises none), and Python's float errors (a division by zero) send the call to the
    compiled kernels, whose ``error_model="numpy"`` gives inf or NaN there instead.
    """
    space = kernels(single_swing)
    if space is K:
        _notice_compile(name, args)
        return getattr(K, name)(*args)
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return getattr(space, name)(*args)
    except Exception:
        return getattr(kernels(single_swing=False), name)(*args)


def take_kernels_as_compiled() -> None:
    """From now on every call takes the compiled kernels (the background compile's process compiles them so)."""
    _state["ready"] = True

