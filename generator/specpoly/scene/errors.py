"""The one exception of the scene front end."""

from __future__ import annotations


class SceneError(Exception):
    """Bad scene input, in one line that names where it is: file, line, field.

    Examples: ``pool.json:12: shapes[2].material: unknown material 'glas'`` or
    ``mesh.obj:57: vertex normal is not finite``.
    """


def located(file: str, line: int | None, field: str, message: str) -> SceneError:
    """Builds the error for a message at a file, an optional line and an optional field path.

    Args:
        file: the file as the user named it (or a built-in scene's name).
        line: 1-based line number, or None where the format has no lines.
        field: dotted/indexed path such as ``shapes[2].transform[0].translate``; may be empty.
        message: what is wrong, lower case, no trailing period.

    Returns:
        The SceneError, for the caller to raise.
    """
    where = f"{file}:{line}" if line is not None else file
    if field:
        where = f"{where}: {field}"
    return SceneError(f"{where}: {message}")
