"""armbench.record: one MCAP log per run, and reading it back.

``Recorder`` writes a run (joint state, reference, controller signals, plant info, body poses and
geometry for Foxglove, the model XML and the run configuration); ``read_log`` reads it back into
numpy arrays, recovering the readable prefix of a run that was killed.
"""

from armbench.record.errors import LogLimitError, LogReadError, TruncatedLogWarning, UnsafeModelError
from armbench.record.limits import Limits
from armbench.record.reader import RunLog, read_log
from armbench.record.recorder import Recorder
from armbench.record.schemas import (
    TOPIC_CONTROLLER,
    TOPIC_PLANT,
    TOPIC_REFERENCE,
    TOPIC_SCENE,
    TOPIC_STATE,
    TOPIC_TF,
)

__all__ = [
    "TOPIC_CONTROLLER",
    "TOPIC_PLANT",
    "TOPIC_REFERENCE",
    "TOPIC_SCENE",
    "TOPIC_STATE",
    "TOPIC_TF",
    "Limits",
    "LogLimitError",
    "LogReadError",
    "Recorder",
    "RunLog",
    "TruncatedLogWarning",
    "UnsafeModelError",
    "read_log",
]
