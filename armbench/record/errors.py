"""Errors and warnings of armbench.record."""


class LogReadError(Exception):
    """A file is not an armbench MCAP log, or is corrupt; the message names the file and why."""


class LogLimitError(LogReadError):
    """A log asks for more than a resource limit allows; the message names the limit and how to raise it."""


class UnsafeModelError(LogReadError):
    """A log's model refers to something outside the log (a file on disk); it is not loaded."""


class TruncatedLogWarning(UserWarning):
    """A log had no MCAP footer (the run was killed); only its complete chunks were read."""
