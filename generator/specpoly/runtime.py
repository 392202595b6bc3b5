"""Access to the compiled runtime, with a clear message when it has not been built."""

from __future__ import annotations

from types import ModuleType


class RuntimeMissing(RuntimeError):
    """The C++ extension is not built."""


def load() -> ModuleType:
    """Imports the pybind11 extension of the C++ runtime.

    Raises:
        RuntimeMissing: when `make build` has not produced it.
    """
    try:
        from . import _specpoly
    except ImportError as error:
        raise RuntimeMissing(
            f"runtime: the C++ extension is not built ({error}); run `make build`"
        ) from error
    return _specpoly
