"""The benchmark suite of ``flagflutter bench``, as a script (same code: flagflutter.bench).

Run (from the repository, with the package importable):

    OPENBLAS_NUM_THREADS=1 python benchmarks/run_suite.py [--repeat 3] [--quick] [--out FILE]

prints the JSON of ``flagflutter bench --json`` and, with ``--out``, also writes it to FILE.
What is timed, and the targets, are described in docs/performance.md.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from flagflutter.bench import run_bench
from flagflutter.jsonable import to_jsonable


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3, help="runs per benchmark (median)")
    ap.add_argument("--march-s", type=float, default=20.0, help="simulated s per march")
    ap.add_argument("--direct-steps", type=int, default=200)
    ap.add_argument("--no-fine", action="store_true", help="skip the fine-lattice flutter")
    ap.add_argument("--quick", action="store_true", help="smoke-test settings")
    ap.add_argument("--out", type=Path, default=None, help="also write the JSON here")
    args = ap.parse_args()
    result = run_bench(repeat=args.repeat, march_s=args.march_s,
                       direct_steps=args.direct_steps, fine=not args.no_fine, quick=args.quick,
                       progress=lambda name: print(f"  {name}", file=sys.stderr))
    text = json.dumps(to_jsonable(result), indent=1)
    print(text)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
