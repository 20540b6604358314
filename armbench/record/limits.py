"""Resource limits for reading a log, checked before anything of that size is allocated.

A log can come from a stranger: a few kilobytes can declare a chunk of terabytes, a model whose data
needs gigabytes, or an episode of 10^12 steps. Each limit below bounds one of these. The defaults are
far above what an armbench run writes (a 1 kHz run of 10 minutes: 2.4 M messages, ~1 GB of JSON) and
far below what would take the machine down.

A limit is raised for one call with ``Limits(name=value)`` (``read_log(path, limits=...)``,
``load_model(..., limits=...)``), or for every call of a process with the environment variable
``ARMBENCH_LIMIT_<NAME>`` (``ARMBENCH_LIMIT_MAX_MESSAGES=50000000 armbench replay run.mcap``).
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass

from armbench.record.errors import LogLimitError

_MiB = 1024 * 1024
_GiB = 1024 * _MiB


@dataclass(frozen=True)
class Limits:
    """The most a log may hold or make armbench allocate; each field is a count or bytes.

    Attributes:
        max_record_bytes: one MCAP record as stored in the file (a compressed chunk, an attachment).
        max_decompressed_bytes: all chunks of the log once decompressed, added up.
        max_messages: messages in the log.
        max_attachment_bytes: all attachments, added up.
        max_model_bytes: a model's buffer (MuJoCo's ``nbuffer``; armbench's robots need < 1 MB).
        max_data_bytes: the simulation data a model asks for on top of its buffer: ``narena`` (the
            ``<size memory>`` arena) plus 8 bytes per ``nuserdata``.
        max_model_elements: each element count of a model (``nbody``, ``njnt``, ``ngeom``, ``nmeshvert``,
            ``ntexdata``, ...), which also bounds what MuJoCo allocates per element.
        max_steps: control steps of an episode that ``replay --verify`` re-simulates, and video frames; the
            default and the variable ``ARMBENCH_LIMIT_MAX_STEPS`` are those of the episode length limit of
            every run (``armbench.envs.arguments``), so a log armbench could write can be verified.
        compile_memory_bytes: address space of the process that compiles an attached XML model.
        compile_seconds: wall time that process may take.
    """

    max_record_bytes: int = 512 * _MiB
    max_decompressed_bytes: int = 4 * _GiB
    max_messages: int = 20_000_000
    max_attachment_bytes: int = 512 * _MiB
    max_model_bytes: int = 256 * _MiB
    max_data_bytes: int = 1 * _GiB
    max_model_elements: int = 10_000_000
    max_steps: int = 1_000_000
    compile_memory_bytes: int = 4 * _GiB
    compile_seconds: int = 120

    @classmethod
    def from_env(cls, environ: dict[str, str] | None = None) -> Limits:
        """Returns the defaults, each overridden by ``ARMBENCH_LIMIT_<NAME>`` when that variable is set.

        Raises:
            ValueError: when a variable is not a positive integer (the message names it).
        """
        environ = os.environ if environ is None else environ
        values = {}
        for f in dataclasses.fields(cls):
            text = environ.get(env_name(f.name))
            if text is None:
                continue
            try:
                value = int(text)
            except ValueError:
                value = 0
            if value <= 0:
                raise ValueError(f"{env_name(f.name)} must be a positive integer, got {text!r}")
            values[f.name] = value
        return cls(**values)

    def check(self, name: str, value: int, what: str) -> None:
        """Raises LogLimitError when value exceeds the limit called name.

        Args:
            name: a field of Limits.
            value: the size the log asks for.
            what: the source of the value, for the message ("chunk at byte 2048 of run.mcap").
        """
        limit = getattr(self, name)
        if value > limit:
            raise LogLimitError(
                f"{what} needs {value:,} ({name.removeprefix('max_').replace('_', ' ')}), over the limit "
                f"{name} = {limit:,}; if you trust this log, raise it with Limits({name}=...) or the "
                f"environment variable {env_name(name)}"
            )


def env_name(field_name: str) -> str:
    """Returns the environment variable that sets a limit (``ARMBENCH_LIMIT_MAX_MESSAGES``)."""
    return f"ARMBENCH_LIMIT_{field_name.upper()}"


def resolve(limits: Limits | None) -> Limits:
    """Returns limits, or the defaults with the environment applied when None."""
    return Limits.from_env() if limits is None else limits
