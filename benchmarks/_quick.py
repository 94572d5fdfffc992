"""The ``--quick`` option of every benchmark: the script runs end to end in its cheapest
form, only to show that it still runs against the package (tests/test_benchmarks.py runs
each script so); its figures then mean nothing, and it says so in :data:`LINE`."""

from __future__ import annotations

import argparse

LINE = "quick run: the figures only show that the script runs"


def parser_with_quick(doc: str, cheapest: str) -> argparse.ArgumentParser:
    """A parser described by the first line of ``doc``, with ``--quick``: ``cheapest``
    says what the quick run does."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help=f"{cheapest}: only checks that the script runs")
    return parser


def quick_run(doc: str, cheapest: str) -> bool:
    """Whether the command line (``--quick`` alone) asks for the quick run; says so if it
    does."""
    quick = parser_with_quick(doc, cheapest).parse_args().quick
    if quick:
        print(LINE)
    return quick
