"""For a script the C++ command starts before its data exists (PlotInAdvance in
tools/commands/common.hpp): with WTSIM_PLOT_WHEN_READY=1, wait_until_ready() returns once the
command writes "go" on standard input, the imports done meanwhile; at an end of input (the command
failed or was stopped before its files were complete) the script exits without drawing. Ctrl-C is
ignored while waiting (the command decides whether there is something to draw) and acts again as
usual once the files are there. Without the variable it returns at once."""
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
