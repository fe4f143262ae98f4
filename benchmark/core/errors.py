"""The one exception the command line turns into a one-line ``error:`` and exit status 2.

Raise ``BadInput`` for what a user gave (a flag, a file, a name) and cannot be used; any other
exception is a bug and keeps its traceback. It is a ``ValueError``, so library callers that
catch ``ValueError`` keep working.
"""


class BadInput(ValueError):
    """User input that cannot be used: reported in one line, exit status 2."""
