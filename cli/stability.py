"""``scanline stability``: run the numerical stability cases and print a pass/fail table.

The cases are the renderer/diagnostics/stability/ package's (the same functions
tests/test_stability.py asserts). Exit status 0 when every case selected passes, 1 otherwise.
"""
import sys
import time

import click

from renderer import __version__


def _table(rows):
    """Rows of strings as a plain fixed-width table with a rule under the header."""
    widths = [max(len(row[k]) for row in rows) for k in range(len(rows[0]))]
    lines = []
    for n, row in enumerate(rows):
        lines.append("  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip())
        if n == 0:
            lines.append("  ".join("-" * w for w in widths))
    return lines


@click.command()
@click.option("-k", "--case", "patterns", multiple=True, metavar="TEXT",
              help="Run only the cases whose function name contains TEXT. Repeatable.")
@click.option("--list", "list_only", is_flag=True, help="List the cases and exit.")
@click.option("--details/--no-details", default=True, show_default=True,
              help="Print each case's extra lines (tables, first failing inputs).")
@click.version_option(__version__, "--version", prog_name="scanline")
def stability(patterns, list_only, details):
    """Run the stiff and extreme numerical cases; exit 0 when all pass, 1 otherwise."""
    from renderer.diagnostics import stability as cases

    chosen = [c for c in cases.CASES
              if not patterns or any(p in c.__name__ for p in patterns)]
    if list_only:
        for case in chosen:
            doc = " ".join((case.__doc__ or "").split("\n\n")[0].split())
            click.echo(f"{case.__name__}: {doc.split('. ')[0].split(': ')[0]}")
        return
    if not chosen:
        click.echo(f"error: no case matches {', '.join(patterns)}", err=True)
        sys.exit(2)
    start = time.perf_counter()
    results = [cases.run_case(case) for case in chosen]
    rows = [("case", "property", "figure", "verdict")]
    rows += [(r.name, r.property, r.figure, "pass" if r.passed else "FAIL") for r in results]
    for line in _table(rows):
        click.echo(line)
    failed = sum(not r.passed for r in results)
    click.echo(f"{len(results) - failed} passed, {failed} failed "
               f"in {time.perf_counter() - start:.1f} s")
    if details:
        for r in results:
            if r.details:
                click.echo(f"\n{r.name} ({'pass' if r.passed else 'FAIL'}):")
                for line in r.details:
                    click.echo(f"  {line}")
    sys.exit(1 if failed else 0)
