"""Shared fixtures: the CLI binary the cross-checks run, and a runtime dir for Mesa's loader.

Under CI=true nothing skips: a missing binary or reader is a failure.
"""

import _thread
import os
import signal
import subprocess
import tempfile
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CI = os.environ.get("CI") == "true"

# Mesa's Vulkan loader warns on every instance without a runtime dir; give it a private one.
os.environ.setdefault("XDG_RUNTIME_DIR", tempfile.mkdtemp())


class Interrupted(Exception):
    """What `seconds_to_interrupt`'s SIGINT handler raises (a KeyboardInterrupt would end the
    pytest run)."""


def seconds_to_interrupt(call, after: float) -> float:
    """Runs `call` with Ctrl-C (SIGINT) sent `after` seconds in, asserts that it ends with the
    handler's exception, and returns how long after the signal the handler ran."""
    times = {}

    def stop(signum, frame):
        times["handled"] = time.monotonic()
        raise Interrupted()

    def interrupt():
        times["sent"] = time.monotonic()
        _thread.interrupt_main()

    before = signal.signal(signal.SIGINT, stop)
    timer = threading.Timer(after, interrupt)
    try:
        timer.start()
        with pytest.raises(Interrupted):
            call()
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, before)
    return times["handled"] - times["sent"]


def need(condition: bool, why: str) -> None:
    """Skip when `condition` fails, except in CI where it is an error."""
    if not condition:
        if CI:
            pytest.fail(f"{why} (CI=true: nothing skips)")
        pytest.skip(why)


@pytest.fixture(scope="session")
def cli():
    """Runs the facevo CLI: $FACEVO_BIN, else target/debug/facevo (what `cargo test` builds),
    else target/release/facevo. Returns a function taking the arguments."""
    candidates = [os.environ.get("FACEVO_BIN"), ROOT / "target/debug/facevo",
                  ROOT / "target/release/facevo"]
    found = next((Path(c) for c in candidates if c and Path(c).is_file()), None)
    need(found is not None, "no facevo binary: run `cargo build` or set FACEVO_BIN")

    def run(*args: str) -> subprocess.CompletedProcess:
        p = subprocess.run([str(found), *map(str, args)], capture_output=True, text=True)
        shown = ' '.join(a if len(a) < 80 else a[:60] + '…' for a in map(str, args))
        assert p.returncode == 0, f"facevo {shown} failed:\n{p.stderr}"
        return p

    return run


