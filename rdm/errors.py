"""Errors a user can act on: one line naming the field and the problem."""


class RdmInputError(ValueError):
    """Bad user input (robot description, task file, scenario). `field` is a dotted path."""

    def __init__(self, field: str, problem: str, source: str | None = None):
        self.field = field
        self.problem = problem
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(f"{where}{field}: {problem}")
