"""FanOut: one episode loop feeding several sinks (the MCAP Recorder, a LiveStream) through one interface."""

from __future__ import annotations

from typing import Any


class FanOut:
    """Forwards ``log_step`` and ``close`` to every sink, in order.

    ``close`` closes every sink even when one of them raises, then raises the first error.

    Args:
        sinks: objects with the Recorder's ``log_step(...)`` and ``close(status=, error=, summary=)``.
    """

    def __init__(self, *sinks: Any) -> None:
        """Keeps the sinks."""
        self.sinks = sinks

    def log_step(self, *args: Any, **kwargs: Any) -> None:
        """Logs the step to every sink."""
        for sink in self.sinks:
            sink.log_step(*args, **kwargs)

    def close(self, **kwargs: Any) -> None:
        """Closes every sink with the same arguments."""
        first: BaseException | None = None
        for sink in self.sinks:
            try:
                sink.close(**kwargs)
            except BaseException as error:  # noqa: BLE001 (the others must still close)
                first = first or error
        if first is not None:
            raise first


def fan_out(*sinks: Any) -> Any:
    """Returns None for no sink, the sink itself for one, and a FanOut for several (None entries skipped)."""
    present = [sink for sink in sinks if sink is not None]
    if len(present) <= 1:
        return present[0] if present else None
    return FanOut(*present)
