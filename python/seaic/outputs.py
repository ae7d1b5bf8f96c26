"""A run's output files, written so that a folder never holds a mixed or truncated set.

The files are written into a staging folder inside ``--out`` and moved into place together at the end
(``summary.json`` last, Ctrl-C deferred while they move); files of the previous set that the new one does not
write are removed then. Until the commit the folder keeps the previous complete set; an interrupted run leaves
it untouched. A lock file in the folder makes a second run into the same folder fail at once.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import shutil
import signal
from collections.abc import Iterator

LOCK_NAME = ".seaic-run.lock"
SUMMARY = "summary.json"


class OutputInUse(RuntimeError):
    """Another seaic run writes into the same folder."""


class InterruptedAfterCommit(KeyboardInterrupt):
    """Ctrl-C arrived while the new set was being moved into place: the folder holds the new, complete set."""


class OutputSet:
    """The files of one run in ``out`` (a folder, created if needed)."""

    def __init__(self, out: str):
        self.out = out
        os.makedirs(out, exist_ok=True)
        self._lock = open(os.path.join(out, LOCK_NAME), "a+")
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            self._lock.close()
            if e.errno in (errno.EAGAIN, errno.EACCES):
                raise OutputInUse(f"{out} is in use by another seaic run") from None
            raise
        self._lock.seek(0)
        self._lock.truncate()
        self._lock.write(str(os.getpid()))
        self._lock.flush()
        self.staging = os.path.join(out, f".seaic-staging-{os.getpid()}")
        shutil.rmtree(self.staging, ignore_errors=True)
        os.makedirs(self.staging)

    def commit(self, names: list[str]) -> list[str]:
        """Moves the staged files `names` (basenames) into the folder, summary.json last, and removes the files of
        the previous set that are not among them; Ctrl-C waits until that is done and is then raised as
        InterruptedAfterCommit (the new set is in place). Returns the final paths."""
        previous = _previous_files(self.out)
        ordered = [n for n in names if n != SUMMARY] + ([SUMMARY] if SUMMARY in names else [])
        with deferred_interrupt(InterruptedAfterCommit):
            for name in previous - set(names):
                with contextlib.suppress(FileNotFoundError):
                    os.remove(os.path.join(self.out, name))
            for name in ordered:
                os.replace(os.path.join(self.staging, name), os.path.join(self.out, name))
        return [os.path.join(self.out, n) for n in ordered]

    def close(self) -> None:
        shutil.rmtree(self.staging, ignore_errors=True)
        with contextlib.suppress(OSError):
            fcntl.flock(self._lock, fcntl.LOCK_UN)
        self._lock.close()

    def __enter__(self) -> OutputSet:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _previous_files(out: str) -> set:
    """The files the summary.json in `out` says its set has (empty if there is none)."""
    try:
        with open(os.path.join(out, SUMMARY)) as f:
            files = json.load(f).get("_files", [])
        return {os.path.basename(str(n)) for n in files} | {SUMMARY}
    except (OSError, ValueError, AttributeError):
        return set()


@contextlib.contextmanager
def deferred_interrupt(raised: type[KeyboardInterrupt] = KeyboardInterrupt) -> Iterator[None]:
    """SIGINT waits until the block is done, then ``raised`` is raised."""
    received = []
    try:
        previous = signal.signal(signal.SIGINT, lambda *args: received.append(args))
    except ValueError:  # not the main thread: nothing to defer
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if received:
            raise raised
