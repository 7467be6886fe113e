"""The `servotwin` command line: `main` (cli.main) builds the parser of the command
given and runs it; each group of commands has its own module, and what they share
(common) sits below them all."""
