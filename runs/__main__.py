import sys

from runs.cli import main

if __name__ == "__main__":   # mpi4py.futures workers import this module under another name
    sys.exit(main())
