"""User-facing errors: the CLI prints their message on one line and exits with code 2."""


class VglbError(ValueError):
    """A mistake in what the user asked for (bad name, index, file or value)."""
