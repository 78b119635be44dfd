"""The one base of every error factory-sim raises on purpose.

Each module's own error (a bad file, a floor that cannot be built, a round the rules do not
allow, a damaged study store, ...) is a `FactorySimError`, and a `ValueError` where the input
was a bad value, so a script can catch every one of them with one clause.
"""


class FactorySimError(Exception):
    """Base of the errors factory-sim raises: their message is one line that says what is
    wrong and where."""
