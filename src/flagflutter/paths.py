"""Output paths checked before any computation: the kind of file, a folder in the way, access.

Every command, and every function that writes a file a user named, calls :func:`check_output`
before its analysis runs, so that a bad path costs nothing and is reported in one line naming
the option (``--save: cannot write out/file/out.csv: out/file is not a folder``).
"""

from __future__ import annotations

import os
from pathlib import Path

from flagflutter.errors import InputError

__all__ = ["check_output", "require_suffix"]


def require_suffix(
    path: Path | None, option: str, suffixes: tuple[str, ...], rule: str | None = None
) -> None:
    """Refuse a file name of the wrong kind.

    Parameters
    ----------
    path
        The option's value (``None``: not given, nothing to check).
    option
        The option's name, e.g. ``"--save"``.
    suffixes
        The suffixes allowed (compared in lower case).
    rule
        What the message says is allowed; default ``"the file must end in .nc or .csv"``.

    Raises
    ------
    InputError
        If ``path`` is given and its suffix is not one of ``suffixes``.
    """
    if path is None or path.suffix.lower() in suffixes:
        return
    if rule is None:
        listed = " or ".join(filter(None, (", ".join(suffixes[:-1]), suffixes[-1])))
        rule = f"the file must end in {listed}"
    raise InputError(f"{option}: {rule} (got '{path}')")


def check_output(
    path: Path | None,
    option: str,
    suffixes: tuple[str, ...] | None = None,
    *,
    folder: bool = False,
    rule: str | None = None,
) -> None:
    """Refuse an output path that cannot be written, before any computation starts.

    Call it for every option naming a file or folder a command writes (``--save``, ``--plot``,
    ``--out``, ``--checkpoint``, ``--animate``, ...) before the analysis runs, so that a bad
    path costs nothing. It creates nothing; the writer creates the missing folders later.

    Parameters
    ----------
    path
        The option's value (``None``: not given, nothing to check).
    option
        The option's name, e.g. ``"--save"``; the message starts with it.
    suffixes
        The file suffixes allowed (compared in lower case); ``None``: any (e.g. a folder).
    folder
        ``path`` is a folder the command writes into (``--out DIR``), not a file.
    rule
        What the message says is allowed when the suffix is wrong (see :func:`require_suffix`).

    Raises
    ------
    InputError
        For a wrong suffix, a folder where a file goes (or a file where a folder goes), a
        parent that is a file, or no permission to write the file or create it in the nearest
        existing folder: ``"--save: cannot write out/file/out.csv: out/file is not a folder"``.
    """
    if path is None:
        return
    if suffixes is not None:
        require_suffix(path, option, suffixes, rule)
    head = f"{option}: cannot write {'in ' if folder else ''}{path}"
    if path.is_dir() and not folder:
        raise InputError(f"{head}: it is a folder (give a file name)")
    if path.exists() and folder and not path.is_dir():
        raise InputError(f"{head}: it is a file, not a folder")
    if path.exists() and not os.access(path, os.W_OK | (os.X_OK if folder else 0)):
        raise InputError(f"{head}: no permission to write it")
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if parent.exists() and not parent.is_dir():
        raise InputError(f"{head}: {parent} is not a folder")
    if not path.exists() and not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{head}: no permission to write in {parent}")
