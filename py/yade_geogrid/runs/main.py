"""The command line's entry point, run inside YADE by scripts/geogrid
(`yade -n -x .../yade_geogrid/runs/main.py COMMAND ...`; see cli)."""
import os
import sys

from yade_geogrid.runs import cli

if __name__ == "__main__":   # YADE runs -x scripts as __main__; an import does nothing
    code = cli.main(sys.argv[1:])
    sys.stdout.flush()
    os._exit(code)  # YADE's own exit would drop the status
