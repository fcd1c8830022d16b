"""Exceptions that carry a user-facing, one-line message."""

from __future__ import annotations


class McdprError(Exception):
    """A user error: bad input file, impossible value or wrong argument.

    The command line prints ``str(error)`` as one line on stderr and exits with code 2.
    """


class RobotFileError(McdprError, ValueError):
    """A robot description file that cannot be read or does not validate."""

    def __init__(self, path: str, field: str, message: str):
        self.path = path
        self.field = field
        self.message = message
        where = f"{path}: {field}" if field else str(path)
        super().__init__(f"{where}: {message}")


class PoseError(McdprError, ValueError):
    """A pose at which the analysis is undefined (for example on a cable exit point)."""


class GeometryError(McdprError, ValueError):
    """A wrench set that a polytope route cannot compute at this pose (Qhull cannot resolve its
    precision problems, or hyperplane shifting would need more candidate normals than its cap).

    The message names the route, the reason and what to use instead; it is never a silently
    wrong or incomplete set.
    """
