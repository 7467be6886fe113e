"""The `servotwin` command line: `main` builds the parser of the command given and runs
it (cli.commands, with the commands of its own); each group of commands has its own
module, and what they share (common) sits below them all."""

from .commands import main, parser

__all__ = ["main", "parser"]
