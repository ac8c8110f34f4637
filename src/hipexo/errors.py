"""Exceptions that the command line turns into exit codes.

`InputError` means the user gave something we cannot use (a malformed file, a bad flag, an
inconsistent recording): the CLI prints its message on one line and exits with code 2.
Anything else escaping a command is an internal error (exit code 1).
"""


class InputError(ValueError):
    """Bad input from the user. The message is one line naming the problem."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))
