"""Errors raised for bad user input; the CLI prints them as one line and exits with code 2."""


def one_line(text: str) -> str:
    """``text`` with every character that is not printable (line breaks, controls) escaped, so a
    message naming a user's file or value stays one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


class ScenarioError(ValueError):
    """A scenario or input value is invalid.

    ``field`` names the offending key (``quilt.thickness_m``) or file; ``allowed`` says what is
    accepted. The message is one line whatever the field and value contain.
    """

    def __init__(self, field: str, allowed: str):
        self.field = field
        self.allowed = allowed
        super().__init__(one_line(f"{field}: {allowed}"))
