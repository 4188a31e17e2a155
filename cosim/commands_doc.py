"""Write docs/commands.md from the command-line parsers (``python -m cosim.commands_doc``; ``--check`` compares).

It sits beside cosim/cli.py, outside the layers below it: only the top of the house may import the CLI."""

from __future__ import annotations

import sys
from pathlib import Path

from cosim.cli import docs_markdown

OUT = Path(__file__).resolve().parents[1] / "docs" / "commands.md"


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    text = docs_markdown()
    if "--check" in argv:
        if not OUT.exists() or OUT.read_text() != text:
            print("docs/commands.md is out of date: python -m cosim.commands_doc")
            return 1
        return 0
    OUT.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["OUT", "main"]
