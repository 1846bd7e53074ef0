"""Errors raised for bad user input; the CLI prints them as one line and exits with code 2."""


class ScenarioError(ValueError):
    """A scenario or input value is invalid.

    ``field`` names the offending key (``quilt.thickness_m``) or file; ``allowed`` says what is
    accepted.
    """

    def __init__(self, field: str, allowed: str):
        self.field = field
        self.allowed = allowed
        super().__init__(f"{field}: {allowed}")
