"""`python -m app` is the `bwi` command."""

from app.cli import entry

entry()
