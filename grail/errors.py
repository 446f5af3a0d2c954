"""Typed errors. Each carries a one-line message meant for the user, naming the bad value."""


class GrailError(Exception):
    """Base class for every error GRAIL reports to the user (exit code 2 at the command line)."""


class ConfigError(GrailError):
    """A configuration value is missing, unknown, mistyped or out of range."""


class InputError(GrailError):
    """An input file or data set is unusable (missing, malformed, inconsistent)."""


class LLMError(GrailError):
    """An LLM call failed for good (after retries) or its reply is unusable."""


class PlanningError(GrailError):
    """A planning stage cannot go on (for example no valid domain after all repair rounds)."""


class TaskFailed(GrailError):
    """The run did all its work, but its task failed an outcome gate (mazes not reached, tasks unsolved,
    plans shorter than the robot can drive): exit code 3 at the command line, not 2 (bad input).

    ``summary`` is the run's end-of-run summary, printed before the one line naming what failed.
    """

    def __init__(self, message: str, summary: str = "") -> None:
        super().__init__(message)
        self.summary = summary
