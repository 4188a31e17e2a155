"""One error type for bad input: it names the file, the line (when known) and the field path."""

from __future__ import annotations


class InputError(ValueError):
    """Bad input from a user file or argument.

    The command line turns it into a one-line message and exit status 2, without a traceback.
    """

    def __init__(self, message: str, *, file: str | None = None, field: str | None = None,
                 line: int | None = None):
        self.file = file
        self.field = field
        self.line = line
        self.reason = message
        super().__init__(self._format())

    def _format(self) -> str:
        where = ""
        if self.file:
            where = str(self.file)
            if self.line is not None:
                where += f":{self.line}"
            where += ": "
        field = f"{self.field}: " if self.field else ""
        return f"{where}{field}{self.reason}"


class DefinitionError(InputError):
    """A component definition (wheel, rail, contact data) is invalid."""


__all__ = ["InputError", "DefinitionError"]
