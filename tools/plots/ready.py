"""For a script the C++ command starts before its data exists (PlotInAdvance in
tools/commands/common.hpp): with WTSIM_PLOT_WHEN_READY=1, wait_until_ready() returns once the
command writes "go" on standard input, the imports done meanwhile; at an end of input (the command
failed or was stopped before its files were complete) the script exits without drawing. Ctrl-C is
ignored while waiting (the command decides whether there is something to draw) and acts again as
usual once the files are there. Without the variable it returns at once. exit_now() ends such a
script without the interpreter's teardown, which the command waits for."""
import os
import signal
import sys


def wait_until_ready():
    if os.environ.get("WTSIM_PLOT_WHEN_READY") != "1":
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    line = sys.stdin.readline()
    if line.strip() != "go":
        sys.exit(0)
    signal.signal(signal.SIGINT, previous)


def exit_now(rc):
    """Exits with rc once the standard streams are flushed, skipping the interpreter's teardown
    (with matplotlib loaded, about 0.15 s that the command would wait for). Only for a script
    whose files are all closed by then: the `with` blocks and savefig close theirs."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0 if rc is None else int(rc))
