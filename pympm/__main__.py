"""``python -m pympm``: the same command line as ``pympm`` (see pympm/cli.py)."""
import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main(prog="python -m pympm"))
