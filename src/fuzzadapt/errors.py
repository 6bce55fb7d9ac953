"""Exception classes. Each also subclasses the builtin a caller would expect."""

__all__ = ["ConfigError", "SingularMinorError", "DivergenceError"]


class ConfigError(ValueError):
    """A scenario file or parameter is invalid; the message names the key and what was expected."""


class SingularMinorError(ValueError):
    """A leading principal minor of the control gain matrix is zero (Lemma 1 does not apply)."""


class DivergenceError(RuntimeError):
    """Raised only on request (``result.raise_for_status()``); a diverging run is otherwise an outcome."""
