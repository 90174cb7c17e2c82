"""One exception shape for bad input: a list of lines, each naming the file (and line or field)."""

from __future__ import annotations

__all__ = ["InputProblems"]


class InputProblems(Exception):
    """Bad input; ``problems`` holds one formatted line per problem (the CLI prints them, exit 2)."""

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))
