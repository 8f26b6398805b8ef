"""Entry point run by scripts/geogrid inside YADE (see yade_geogrid.cli)."""
import sys

from yade_geogrid import cli

code = cli.main(sys.argv[1:])
sys.stdout.flush()
import os  # noqa: E402

os._exit(code)  # YADE's own exit would drop the status
