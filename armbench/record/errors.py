"""Errors and warnings of armbench.record."""


class LogReadError(Exception):
    """A file is not an armbench MCAP log, or is corrupt; the message names the file and why."""


class TruncatedLogWarning(UserWarning):
    """A log had no MCAP footer (the run was killed); only its complete chunks were read."""
