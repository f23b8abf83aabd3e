"""Writing files: the one atomic writer, and the checks an output path passes before any computing.

Every file qtraj writes (OpenQASM and qpy files with their JSON layouts, figures, the
reproduction's markdown and JSON) goes through :func:`write_files`: each file is first
written to a temporary file in its own folder, then moved over its name with
:func:`os.replace`. A reader never sees a half-written file, a failure leaves the files
that were there untouched (and no temporary behind), and a symbolic link at a target path
is replaced by the new file, never written through (its target is left as it was).
Several files given together are published as a group: if one cannot be moved into
place, those already moved are put back.

:func:`check_output_file` and :func:`check_output_dir` say up front, before any
computing, whether a path can be written:

* a path that cannot be an output (a parent that is a file, a target that is a folder,
  an empty file name, a wrong suffix) raises :class:`OutputPathError`, a ``ValueError``
  (bad usage: the CLI exits with status 2);
* a folder the process may not write to raises :class:`WriteError`, an ``OSError`` (a
  runtime failure: status 1), as does any failure of the write itself (permission
  denied, disk full); its message is one line, ``cannot write PATH: REASON``.
"""

from __future__ import annotations

import errno
import os
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from functools import cache
from pathlib import Path
from typing import Any, TypeAlias

__all__ = ["OutputPathError", "WriteError", "check_output_file", "check_output_dir", "write_file", "write_files",
           "staging_dir", "publish", "read_json", "parse_json", "sha256_hex"]

PathLike: TypeAlias = "str | os.PathLike[str]"


class OutputPathError(ValueError):
    """A path that cannot be an output file or folder (bad usage; a ``ValueError``)."""


class WriteError(OSError):
    """A file that could not be written (an ``OSError``); ``str()`` is ``cannot write PATH: REASON``."""

    def __init__(self, path: PathLike, reason: str, err: int | None = None) -> None:
        super().__init__(err if err is not None else errno.EIO, reason)
        self.path = os.fspath(path)
        self.filename = self.path
        self.reason = reason

    @classmethod
    def from_os(cls, path: PathLike, exc: OSError) -> WriteError:
        """The ``WriteError`` for ``path`` of an ``OSError`` raised while writing it."""
        return cls(path, _reason(exc), exc.errno)

    def __str__(self) -> str:
        return f"cannot write {self.path}: {self.reason}"

    def __reduce__(self) -> tuple[type[WriteError], tuple[str, str, int | None]]:  # picklable, e.g. across Dask
        return type(self), (self.path, self.reason, self.errno)


def _reason(exc: OSError) -> str:
    text = exc.strerror or str(exc) or type(exc).__name__
    return text[:1].lower() + text[1:] if text[:1].isupper() and not text[1:2].isupper() else text


def _nearest_existing(p: Path) -> Path:
    a = p
    while not os.path.lexists(a):
        if a.parent == a:
            break
        a = a.parent
    return a


def _check_parent(p: Path, shown: str, what: str) -> None:
    """The nearest existing ancestor of ``p`` must be a folder this process may write to."""
    anc = _nearest_existing(p.parent)
    if not anc.is_dir():
        raise OutputPathError(f"{what}: cannot write {shown}: {anc} is not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise WriteError(shown, f"permission denied (folder {anc} is not writable)", errno.EACCES)


#: characters the writer adds to a file's name for its temporary and backup files
#: (``.NAME.XXXXXXXX.tmp``, ``.NAME.PID.K.bak``)
_NAME_OVERHEAD = 24


def _name_max(p: Path) -> int:
    try:
        return int(os.pathconf(_nearest_existing(p), "PC_NAME_MAX"))
    except (OSError, ValueError):
        return 255


def _check_name_lengths(p: Path, shown: str, what: str, file_name: bool) -> None:
    """Every component of ``p`` must fit the file system's name limit (the file's name with
    room for its temporary copy): otherwise the write would fail after the computing."""
    limit = _name_max(p.parent)
    parts = p.parts
    for i, part in enumerate(parts):
        n = len(os.fsencode(part))
        last = i == len(parts) - 1
        room = limit - _NAME_OVERHEAD if (last and file_name) else limit
        if n > room:
            raise OutputPathError(f"{what}: the name {part[:24]!r}... is {n} bytes long; this file system allows "
                                  f"{room} for {'a file qtraj writes' if last and file_name else 'a folder'}")
    try:
        path_max = int(os.pathconf(_nearest_existing(p.parent), "PC_PATH_MAX"))
    except (OSError, ValueError):
        path_max = 4096
    if len(os.fsencode(os.path.abspath(shown))) + _NAME_OVERHEAD > path_max:
        raise OutputPathError(f"{what}: the path is longer than this file system's {path_max} bytes")


def check_output_file(path: PathLike, what: str, suffix: str | None = None) -> Path:
    """Check, before any computing, that ``path`` can be written as a file (``what``: the parameter's name).

    ``suffix`` (e.g. ``".qasm"``): the name must end with it (case-insensitive) and have a
    non-empty stem before it. Raises :class:`OutputPathError` (a ``ValueError``) for a path
    that cannot be an output file, :class:`WriteError` (an ``OSError``) for a folder that
    is not writable. Missing parent folders are fine (they are created when writing).
    """
    shown = os.fspath(path)
    if not shown:
        raise OutputPathError(f"{what}: expected a file name, got an empty path")
    if shown.endswith(("/", os.sep)) or Path(shown).name in ("", ".", ".."):
        raise OutputPathError(f"{what}: {shown!r} names a folder; expected a file name")
    p = Path(shown)
    if suffix is not None:
        if not p.name.lower().endswith(suffix.lower()):
            raise OutputPathError(f"{what}: expected a FILE{suffix} path, got {shown!r}")
        if not p.name[: -len(suffix)].strip("."):
            raise OutputPathError(f"{what}: {shown!r} has no file name before {suffix}")
    _check_name_lengths(p, shown, what, file_name=True)
    if p.is_dir():
        raise OutputPathError(f"{what}: cannot write {shown}: it is a folder")
    _check_parent(p, shown, what)
    return p


def check_output_dir(path: PathLike, what: str, entries: Sequence[tuple[str, str]] = ()) -> Path:
    """Check, before any computing, that ``path`` is or can become a writable folder.

    ``entries``: ``(relative path, "file" | "dir")`` that will be written inside it; one that
    exists as the other kind is refused. Raises like :func:`check_output_file`.
    """
    shown = os.fspath(path)
    if not shown:
        raise OutputPathError(f"{what}: expected a folder, got an empty path")
    p = Path(shown)
    _check_name_lengths(p, shown, what, file_name=False)
    if os.path.lexists(p):
        if not p.is_dir():
            raise OutputPathError(f"{what}: cannot write into {shown}: it is not a folder")
        if not os.access(p, os.W_OK | os.X_OK):
            raise WriteError(shown, "permission denied (the folder is not writable)", errno.EACCES)
    else:
        _check_parent(p, shown, what)
    for rel, kind in entries:
        q = p / rel
        anc = _nearest_existing(q)
        if anc != q and not anc.is_dir():
            raise OutputPathError(f"{what}: cannot write {q}: {anc} is not a folder")
        if anc == q and kind == "dir" and not q.is_dir():
            raise OutputPathError(f"{what}: cannot write into {q}: it is not a folder")
        if anc == q and kind == "file" and q.is_dir():
            raise OutputPathError(f"{what}: cannot write {q}: it is a folder")
    return p


@cache
def _umask() -> int:
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)  # pragma: no cover - not Linux
    os.umask(mask)  # pragma: no cover
    return mask  # pragma: no cover


def _mode_for(target: Path) -> int:
    """The mode the new file gets: that of the regular file it replaces, else 0o666 less the umask."""
    try:
        st = os.lstat(target)
    except OSError:
        return 0o666 & ~_umask()
    import stat

    return stat.S_IMODE(st.st_mode) if stat.S_ISREG(st.st_mode) else 0o666 & ~_umask()


def _make_parents(folder: Path, shown: str) -> list[Path]:
    """Create ``folder`` and its missing parents; return those created (deepest last)."""
    missing: list[Path] = []
    a = folder
    while not os.path.lexists(a) and a.parent != a:
        missing.append(a)
        a = a.parent
    if os.path.lexists(a) and not a.is_dir():
        raise WriteError(shown, f"{a} is not a folder", errno.ENOTDIR)
    created: list[Path] = []
    for d in reversed(missing):
        try:
            d.mkdir()
        except FileExistsError:
            if not d.is_dir():
                raise WriteError(shown, f"{d} is not a folder", errno.ENOTDIR) from None
            continue
        except OSError as exc:
            _remove_dirs(created)
            raise WriteError.from_os(shown, exc) from exc
        created.append(d)
    return created


def _remove_dirs(created: Sequence[Path]) -> None:
    for d in reversed(created):
        try:
            d.rmdir()
        except OSError:
            pass


def _unlink(p: Path) -> None:
    try:
        os.unlink(p)
    except OSError:
        pass


def publish(moves: Sequence[tuple[PathLike, PathLike]]) -> list[Path]:
    """Move each staged ``(source, target)`` over its target with :func:`os.replace`, as a group.

    If a move fails, the targets already replaced get their previous files back (those
    that did not exist are removed) and :class:`WriteError` names the target that failed;
    the sources are left for the caller to remove.
    """
    done: list[tuple[Path, Path | None]] = []  # (target, backup of what it replaced)
    try:
        for src, dst in moves:
            d = Path(dst)
            backup: Path | None = None
            if os.path.lexists(d):
                backup = d.with_name(f".{d.name}.{os.getpid()}.{len(done)}.bak")
                try:
                    os.link(d, backup, follow_symlinks=False)
                except OSError:
                    backup = None  # no hard links here: the replace still is atomic, only not undoable
            try:
                os.replace(src, d)
            except OSError as exc:
                if backup is not None:
                    _unlink(backup)
                raise WriteError.from_os(d, exc) from exc
            done.append((d, backup))
    except BaseException:
        for d, backup in reversed(done):
            if backup is not None:
                try:
                    os.replace(backup, d)
                except OSError:
                    _unlink(backup)
            else:
                _unlink(d)
        raise
    for _, backup in done:
        if backup is not None:
            _unlink(backup)
    return [Path(dst) for _, dst in moves]


def write_files(files: Sequence[tuple[PathLike, str | bytes]], *, fsync: bool = False) -> list[Path]:
    """Write every ``(path, data)`` atomically, as a group: all of them or none.

    Each file is written to a temporary file in its own folder (``str`` data as UTF-8),
    then all are moved into place (:func:`publish`). Missing parent folders are created
    (and removed again on failure). ``fsync``: flush each file, and its folder, to disk
    before returning. Any failure raises :class:`WriteError` and leaves the previous
    files, if any, as they were.
    """
    staged: list[tuple[Path, Path]] = []
    created: list[Path] = []
    try:
        for path, data in files:
            target = Path(path)
            shown = os.fspath(path)
            if target.is_dir():
                raise WriteError(shown, "it is a folder", errno.EISDIR)
            created += _make_parents(target.parent, shown)
            raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
            try:
                fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
            except OSError as exc:
                raise WriteError.from_os(shown, exc) from exc
            staged.append((Path(tmp_name), target))
            try:
                with os.fdopen(fd, "wb") as fh:
                    os.fchmod(fh.fileno(), _mode_for(target))
                    fh.write(raw)
                    if fsync:
                        fh.flush()
                        os.fsync(fh.fileno())
            except OSError as exc:
                raise WriteError.from_os(shown, exc) from exc
        out = publish(staged)
    except BaseException:
        for tmp, _ in staged:
            _unlink(tmp)
        _remove_dirs(created)
        raise
    if fsync:
        for folder in {t.parent for _, t in staged}:
            try:
                dfd = os.open(folder, os.O_RDONLY)
            except OSError:  # pragma: no cover - a folder that cannot be opened cannot be synced
                continue
            try:
                os.fsync(dfd)
            except OSError:  # pragma: no cover - some file systems refuse fsync on folders
                pass
            finally:
                os.close(dfd)
    return out


def write_file(path: PathLike, data: str | bytes, *, fsync: bool = False) -> Path:
    """Write one file atomically (see :func:`write_files`)."""
    return write_files([(path, data)], fsync=fsync)[0]


@contextmanager
def staging_dir(folder: PathLike, shown: PathLike | None = None) -> Iterator[Path]:
    """A temporary folder inside ``folder`` (created if missing), removed with whatever is left in it.

    For writers that insist on writing files themselves (matplotlib's family figures):
    let them write into it, then :func:`publish` the files to ``folder``. On failure the
    folders this created are removed too. ``shown``: the path named in a :class:`WriteError`.
    """
    base = Path(folder)
    label = os.fspath(shown if shown is not None else folder)
    created = _make_parents(base, label)
    ok = False
    try:
        try:
            tmp = Path(tempfile.mkdtemp(prefix=".qtraj-", suffix=".tmp", dir=base))
        except OSError as exc:
            raise WriteError.from_os(label, exc) from exc
        try:
            yield tmp
            ok = True
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    finally:
        if not ok:
            _remove_dirs(created)


#: the deepest nesting :func:`parse_json` accepts (qtraj's own files nest a few levels)
MAX_JSON_DEPTH = 64


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise ValueError(f"duplicate key {k!r}")
        out[k] = v
    return out


def _depth(obj: Any) -> int:
    depth, level = 0, [obj]
    while level:
        depth += 1
        if depth > MAX_JSON_DEPTH:
            return depth
        nxt: list[Any] = []
        for o in level:
            if isinstance(o, dict):
                nxt.extend(o.values())
            elif isinstance(o, list):
                nxt.extend(o)
        level = nxt
    return depth


def parse_json(text: str, where: str) -> Any:
    """JSON text as Python objects, defensively: a syntax error, a duplicate key, nesting deeper
    than :data:`MAX_JSON_DEPTH` or a non-finite number literal (``NaN``, ``Infinity``) is a
    ``ValueError`` naming ``where`` (the file), in one line."""
    import json

    def bad_constant(name: str) -> Any:
        raise ValueError(f"the non-JSON number {name}")

    try:
        obj = json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=bad_constant)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{where}: not JSON ({exc})") from None
    except RecursionError:
        raise ValueError(f"{where}: not a qtraj file: JSON nested deeper than {MAX_JSON_DEPTH} levels") from None
    except ValueError as exc:
        raise ValueError(f"{where}: not a qtraj file: {exc}") from None
    if _depth(obj) > MAX_JSON_DEPTH:
        raise ValueError(f"{where}: not a qtraj file: JSON nested deeper than {MAX_JSON_DEPTH} levels")
    return obj


def read_json(path: PathLike, what: str | None = None) -> Any:
    """A JSON input file (see :func:`parse_json`); a missing, unreadable or non-UTF-8 file is a ``ValueError``."""
    shown = os.fspath(path)
    p = Path(shown)
    if not p.is_file():
        raise ValueError(f"{shown}: no such file")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{shown}: not JSON (not UTF-8 text)") from None
    return parse_json(text, shown)


def sha256_hex(data: str | bytes) -> str:
    """The SHA-256 of ``data`` (``str`` as UTF-8), in hex: what a layout records of its circuit file."""
    import hashlib

    return hashlib.sha256(data.encode("utf-8") if isinstance(data, str) else data).hexdigest()
