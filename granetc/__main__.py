import sys

from .cli import main

# The guard matters: mpi4py.futures (like multiprocessing's spawn) re-imports the
# parent's __main__ module in its workers as __mp_main__; without it every worker
# would run the CLI again.
if __name__ == "__main__":
    sys.exit(main())
