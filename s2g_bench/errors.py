"""The package's exception hierarchy.

Every error raised on purpose by s2g-bench derives from :class:`S2GError`, so a caller can
catch the package's errors without catching unrelated bugs.
"""


class S2GError(Exception):
    """Base class of every s2g-bench error."""


class ConfigError(S2GError, ValueError):
    """A configuration value is out of range or of the wrong kind."""


class UnknownObjectError(S2GError, KeyError):
    """An object category, part or voice name is not in the library."""

    def __str__(self) -> str:  # KeyError quotes its message; keep it readable.
        return str(self.args[0]) if self.args else ""


class InvalidActionError(S2GError, ValueError):
    """An action has the wrong shape or holds NaN or inf."""


class RenderBackendError(S2GError, RuntimeError):
    """No offscreen OpenGL backend (EGL or OSMesa) could be started."""


class AssetError(S2GError, RuntimeError):
    """A model or asset file is missing or does not compile."""


class AudioError(S2GError, ValueError):
    """Audio is empty, non-finite, at the wrong rate or otherwise unusable."""


class CheckpointError(S2GError, RuntimeError):
    """A checkpoint is missing, corrupt or does not match the model."""


class DataError(S2GError, ValueError):
    """A dataset or cache file is missing, truncated, corrupt or does not match its record."""
