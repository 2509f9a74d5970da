"""Exec a command that gets SIGTERM when its parent dies, even by SIGKILL (Linux PR_SET_PDEATHSIG).

Usage: die_with_parent.py PARENT_PID PROGRAM [ARGS...]. The flag is set here and survives the
exec, so the PID bringup recorded stays the node's own. If the parent is already gone (it died
before the flag was set) the command never starts.

Bringup launches its nodes through this rather than a Popen preexec_fn: a preexec_fn forces a
plain fork() of the multi-threaded bringup process (DDS threads), which delays and staggers the
node start-ups enough to expose start-up races between the nodes.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys

PR_SET_PDEATHSIG = 1


def main() -> None:
    parent, program = int(sys.argv[1]), sys.argv[2:]
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) != 0:
        raise SystemExit(f"die_with_parent: prctl failed: {os.strerror(ctypes.get_errno())}")
    if os.getppid() != parent:
        raise SystemExit(0)
    os.execv(program[0], program)


if __name__ == "__main__":
    main()
