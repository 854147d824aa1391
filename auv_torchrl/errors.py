"""The project's exception types: each names the file or setting at fault in its message."""


class AUVTorchRLError(Exception):
    """Base class of every error this package raises on purpose."""


class ConfigError(AUVTorchRLError, ValueError):
    """An invalid or incompatible configuration, detected before any simulation or worker starts."""


class OceanDataError(AUVTorchRLError, ValueError):
    """A current data file that cannot be read or does not follow ROMS conventions."""


class OutOfDomainError(AUVTorchRLError, ValueError):
    """A current query outside the data's time span, grid, or wet volume."""


class CheckpointError(AUVTorchRLError, RuntimeError):
    """A missing or corrupt checkpoint or run directory."""


class WorkerError(AUVTorchRLError, RuntimeError):
    """A collector or evaluator worker process died or stopped answering."""


class ReportError(AUVTorchRLError, ValueError):
    """Evaluation results that are missing or of another schema."""
