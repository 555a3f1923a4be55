"""The commands' one rule for bad input: one line on standard error, exit status 2."""
import sys

import click

from renderer.errors import ScanlineError


def fail(err):
    click.echo(f"error: {err}", err=True)
    sys.exit(2)


class Command(click.Command):
    """A command whose input errors (ScanlineError) end in one line and exit status 2."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except ScanlineError as err:
            fail(err)
