"""Results folders that sidestep owns: a marker listing what it wrote, a lock, a race-free swap
and the clean-up of what an interrupted run left behind.

The rule (the README states it too): a folder is sidestep's if it holds the marker file
`MARKER`, a JSON object ``{"written_by": "sidestep", "files": [...]}`` that sidestep writes into
every folder it builds, listing the files it put there. sidestep deletes only the files a marker
lists (and their temporary files, `atomic_file`'s ``.NAME.PID.HEX.tmp``), never anything else:

* a folder without the marker is never replaced (`check_output_folder` refuses it);
* when a folder with the marker is replaced, every entry it holds that its marker does not list
  (a user's ``notes.txt``) is moved into the new folder, or, if the new folder has a file of
  that name, left in the hidden retired folder with a warning;
* a new folder is built as ``.NAME.XXXXXXXX.staging`` beside its final place and the old one
  retired as ``.NAME.XXXXXXXX.retired``; such a folder left by a killed run (its writer holds an
  exclusive lock on it while alive) is cleaned by the next write into the same parent: a
  retired folder whose final one is missing is renamed back, any other loses its listed files
  and is removed if that leaves it empty.

Swaps and clean-ups in one parent folder hold an exclusive `flock` on that folder, so two
writers of the same name (two processes, two machines on one POSIX file system) cannot race
between the check and the renames.
"""

from __future__ import annotations

import json
import os
import re
import sys
import tempfile
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from sidestep.atomic import write_atomically
from sidestep.errors import OutputError, OutputWarning

#: The marker file of a folder sidestep wrote.
MARKER = ".sidestep-files.json"

_LEFTOVER = re.compile(r"\.(?P<name>.+)\.[a-z0-9_]{8}\.(?P<kind>staging|retired)")
_TEMPORARY = re.compile(r"\.(?P<name>.+)\.[0-9]+\.[0-9a-f]{32}\.tmp")


def listed_files(folder: Path) -> list[str] | None:
    """The files the marker of ``folder`` lists, or None if it has no valid marker (not a
    folder sidestep wrote)."""
    try:
        marker = json.loads((folder / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(marker, dict) or marker.get("written_by") != "sidestep":
        return None
    files = marker.get("files")
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        return None
    return [f for f in files if f and f not in (".", "..") and "/" not in f and "\\" not in f]


def check_output_folder(out_root: Path, name: str) -> Path:
    """The folder ``out_root / name`` results would go to, checked to be safe to (re)write.

    Raises:
        OutputError: ``out_root`` is not a writable folder, or the target exists and is not a
            folder sidestep wrote (no `MARKER`).
    """
    final = out_root / name
    if out_root.exists() and not out_root.is_dir():
        raise OutputError(f"{out_root}: exists and is not a folder")
    existing = next((p for p in (out_root, *out_root.parents) if p.exists()), Path("."))
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputError(
            f"{existing}: cannot write results there (permission denied or read-only)"
        )
    if final.exists() and not (final.is_dir() and listed_files(final) is not None):
        raise OutputError(
            f"{final}: exists and does not hold sidestep results (no {MARKER}); remove it or "
            "choose another -o"
        )
    return final


def _lock(folder: Path, blocking: bool = True) -> int | None:
    """An open descriptor of ``folder`` holding an exclusive `flock` on it (released when it is
    closed or the process dies, even by kill -9), or None if ``blocking`` is off and another
    process holds it. Where `fcntl` does not exist, a descriptor without a lock."""
    descriptor = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    if sys.platform == "win32":
        return descriptor
    import fcntl

    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX | (0 if blocking else fcntl.LOCK_NB))
    except BlockingIOError:
        os.close(descriptor)
        return None
    except BaseException:
        os.close(descriptor)
        raise
    return descriptor


@contextmanager
def _locked(folder: Path) -> Iterator[None]:
    """Hold `_lock` on ``folder`` for the block."""
    descriptor = _lock(folder)
    try:
        yield
    finally:
        if descriptor is not None:
            os.close(descriptor)


def _is_listed(name: str, listed: set[str]) -> bool:
    """True if ``name`` is one of ``listed`` or a temporary file of one (`atomic_file`'s)."""
    temporary = _TEMPORARY.fullmatch(name)
    return name in listed or (temporary is not None and temporary["name"] in listed)


def _remove_listed(folder: Path, files: list[str]) -> bool:
    """Delete the listed files of ``folder``, their temporary files and the marker; remove the
    folder if that empties it. Returns True if it is gone."""
    listed = {*files, MARKER}
    for entry in folder.iterdir():
        if _is_listed(entry.name, listed) and (entry.is_file() or entry.is_symlink()):
            entry.unlink(missing_ok=True)
    try:
        folder.rmdir()
    except OSError:
        warnings.warn(
            OutputWarning(f"{folder}: kept, it holds files sidestep did not write"), stacklevel=3
        )
        return False
    return True


def clean_leftovers(out_root: Path) -> None:
    """Clean the staging and retired folders killed runs left in ``out_root`` (see the module
    docstring); folders still locked by a live writer, or without a marker, are left alone.
    Call it holding ``out_root``'s lock."""
    for entry in sorted(out_root.iterdir()):
        match = _LEFTOVER.fullmatch(entry.name)
        if match is None or not entry.is_dir() or entry.is_symlink():
            continue
        descriptor = _lock(entry, blocking=False)
        if descriptor is None:
            continue  # its writer is alive
        try:
            files = listed_files(entry)
            final = out_root / match["name"]
            if files is None:
                continue
            if match["kind"] == "retired" and not os.path.lexists(final):
                entry.rename(final)  # a swap cut short: the old results go back
            else:
                _remove_listed(entry, files)
        finally:
            os.close(descriptor)


class StagingFolder:
    """A new results folder being built beside its final place, locked while it lives.

    Every file is announced with `add` before it is written, so the marker always lists every
    file the folder may hold; `commit` swaps it into place.
    """

    def __init__(self, out_root: Path, name: str) -> None:
        self.out_root = out_root
        self.name = name
        self.path = Path(tempfile.mkdtemp(prefix=f".{name}.", suffix=".staging", dir=out_root))
        self._files: list[str] = []
        self._descriptor = _lock(self.path)
        try:
            self._write_marker()
        except BaseException:
            self.discard()
            raise

    def _write_marker(self) -> None:
        marker = {"written_by": "sidestep", "files": self._files}
        write_atomically(self.path / MARKER, (json.dumps(marker, indent=1) + "\n").encode())

    def add(self, *names: str) -> list[Path]:
        """List ``names`` in the marker (before they are written); their paths."""
        self._files += [n for n in names if n not in self._files]
        self._write_marker()
        return [self.path / n for n in names]

    def commit(self) -> Path:
        """Put the folder in place of ``out_root / name``, replacing an older folder sidestep
        wrote, and return its final path.

        Raises:
            OutputError: the target appeared meanwhile and is not sidestep's.
        """
        final = self.out_root / self.name
        os.chmod(self.path, 0o755)
        with _locked(self.out_root):
            clean_leftovers(self.out_root)
            if not os.path.lexists(final):
                self.path.rename(final)
            else:
                self._replace(final)
        self.close()
        return final

    def _replace(self, final: Path) -> None:
        old_files = listed_files(final) if final.is_dir() and not final.is_symlink() else None
        if old_files is None:
            raise OutputError(f"{final}: appeared meanwhile and does not hold sidestep results")
        retired = Path(
            tempfile.mkdtemp(prefix=f".{self.name}.", suffix=".retired", dir=final.parent)
        )
        retired.rmdir()
        final.rename(retired)
        self.path.rename(final)
        listed = {*old_files, MARKER}
        for entry in retired.iterdir():
            if not _is_listed(entry.name, listed) and not os.path.lexists(final / entry.name):
                entry.rename(final / entry.name)  # a user's file stays with the results
        _remove_listed(retired, old_files)

    def discard(self) -> None:
        """Remove the folder's own files (and the folder, if nothing else is in it)."""
        _remove_listed(self.path, self._files)
        self.close()

    def close(self) -> None:
        """Release the folder's lock (once)."""
        if self._descriptor is not None:
            os.close(self._descriptor)
            self._descriptor = None
