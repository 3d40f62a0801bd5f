"""The project's error types.

Every failure caused by bad input (a stream, a BVH file, a table file, a
parameter) is raised as a subclass of :class:`MbmcError`, carrying the place
where it was found, so the CLI can print one line and exit 1.
"""

import contextlib


class MbmcError(Exception):
    """Base class of every error MBMC raises on bad input."""

    def __init__(self, message: str, *, path: str | None = None):
        super().__init__(message)
        self.message = message
        self.path = path

    def where(self) -> str:
        return self.path or ""

    def __str__(self) -> str:
        place = self.where()
        return f"{place}: {self.message}" if place else self.message

    def __reduce__(self):
        # Pickled whole (place included), so an error raised in a worker
        # process of a distributed run reaches the user as it was raised.
        return _restore_error, (type(self), self.args, self.__dict__)


def _restore_error(cls, args, state):
    error = cls.__new__(cls)
    Exception.__init__(error, *args)
    error.__dict__.update(state)
    return error


class BvhError(MbmcError):
    """A BVH file is malformed; ``line`` is 1-based."""

    def __init__(self, message: str, *, path: str | None = None, line: int | None = None):
        super().__init__(message, path=path)
        self.line = line

    def where(self) -> str:
        parts = [p for p in (self.path, f"line {self.line}" if self.line else None) if p]
        return ":".join(parts) if self.path and self.line else ", ".join(parts)


class ExrError(MbmcError):
    """An EXR file is missing, unreadable or not an MBMC sample table."""


class ParameterError(MbmcError):
    """A parameter value (CLI option, API argument) is out of its legal range."""


class SkeletonMismatchError(MbmcError):
    """Tables or clips belong to a different skeleton (DOF layout or group map)."""


class BitstreamError(MbmcError):
    """A stream violates the specification.

    ``error_class`` is one of the conformance error classes of the spec's
    conformance clause (for example ``"crc"``, ``"truncated"``,
    ``"range"``, ``"level"``, ``"profile"``, ``"syntax"``); ``byte_offset``,
    ``bit_offset``, ``unit`` and ``element`` say where.
    """

    def __init__(self, message: str, *, error_class: str = "syntax", path: str | None = None,
                 byte_offset: int | None = None, bit_offset: int | None = None,
                 unit: str | None = None, element: str | None = None):
        super().__init__(message, path=path)
        self.error_class = error_class
        self.byte_offset = byte_offset
        self.bit_offset = bit_offset
        self.unit = unit
        self.element = element

    def where(self) -> str:
        parts = []
        if self.path:
            parts.append(self.path)
        if self.byte_offset is not None:
            parts.append(f"byte {self.byte_offset}")
        if self.bit_offset is not None:
            parts.append(f"bit {self.bit_offset}")
        if self.unit:
            parts.append(f"unit {self.unit}")
        if self.element:
            parts.append(f"element {self.element}")
        return ", ".join(parts)

    def __str__(self) -> str:
        place = self.where()
        text = f"[{self.error_class}] {self.message}"
        return f"{place}: {text}" if place else text


@contextlib.contextmanager
def naming_file(path):
    """Give errors that do not name a file the name of ``path``: the layers
    inside a unit's payload (bit reader, syntax, arithmetic decoder) see
    only bytes, so their callers, who know the file, attach it."""
    try:
        yield
    except MbmcError as exc:
        if exc.path is None:
            exc.path = str(path)
        raise
