"""Safe output files: written in full to a temporary file, then moved into place.

Every output of wearsim goes through :func:`atomic_path` (or :func:`write_bytes` and
:func:`hdf5_output`, built on it): the data are written to ``.<name>.<random>.part``
beside the target, flushed to disk, and renamed over the target in one step. An OS
error on the way (no space, no permission, a read-only file system, a quota) removes the
temporary file and becomes an :class:`~wearsim.errors.OutputError` (exit status 4)
naming the path and the cause; the target is left as it was.

HDF5 files are built in memory (:func:`hdf5_output`) and written with plain writes, so
that a full disk is an ordinary ``OSError`` rather than a failure inside the HDF5
library (which can leave its file objects in a state that crashes the interpreter).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from wearsim.errors import InputError, OutputError, WearsimError

PART_SUFFIX = ".part"


def check_output(path: str | Path, force: bool = False, *,
                 suffixes: tuple[str, ...] | None = None,
                 inputs: tuple[str | Path, ...] = ()) -> Path:
    """Check an output path before any work is done.

    Refuses an existing file unless ``force``, a folder, a name without one of
    ``suffixes`` (e.g. ``(".h5", ".hdf5")``), a path that is one of the command's
    ``inputs`` (even with ``force``: an output never replaces an input), and a
    missing folder (InputError, exit 2); a folder that cannot be written to is an
    OutputError (exit 4), found by creating and removing a probe file.
    """
    path = Path(path)
    if suffixes is not None and not path.name.lower().endswith(suffixes):
        raise InputError("unknown output format", file=str(path),
                         expected="a file name ending in " + " or ".join(suffixes))
    if path.is_dir():
        raise InputError("is a folder", file=str(path), expected="a file name")
    for source in inputs:
        if same_file(path, source):
            raise InputError("the output would replace an input of the command",
                             file=str(path), expected=f"another name than the input {source}")
    if path.exists() and not force:
        raise InputError("the output file exists", file=str(path),
                         expected="a new file name, or --force to overwrite it")
    if not path.parent.exists():
        raise InputError("the output folder does not exist", file=str(path),
                         expected="an existing folder")
    probe_folder(path.parent, str(path))
    return path


def same_file(a: str | Path, b: str | Path) -> bool:
    """Whether two paths name the same file (also through links or ``..``)."""
    a, b = Path(a), Path(b)
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return a.resolve() == b.resolve()


def probe_folder(folder: str | Path, name: str | None = None) -> None:
    """OutputError unless a file can be created in ``folder`` (a read-only file system,
    missing permission): tried with a temporary file, removed at once."""
    folder = Path(folder)
    try:
        fd, tmp = tempfile.mkstemp(prefix=".wearsim-probe.", suffix=PART_SUFFIX, dir=folder)
    except OSError as exc:
        raise OutputError.from_os_error(name or str(folder), exc) from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)


def make_folder(folder: str | Path) -> Path:
    """Create an output folder (and its parents); OutputError if it cannot be made."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError("exists and is not a folder", file=str(folder),
                         expected="a folder name")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError.from_os_error(str(folder), exc) from None
    return folder


def stale_parts(path: str | Path) -> list[Path]:
    """Temporary files of ``path`` left by a writer that was killed."""
    path = Path(path)
    if not path.parent.is_dir():
        return []
    return sorted(path.parent.glob(f".{glob_escape(path.name)}.*{PART_SUFFIX}"))


def glob_escape(text: str) -> str:
    return "".join(f"[{c}]" if c in "*?[]" else c for c in text)


def remove_stale_parts(path: str | Path) -> None:
    """Remove the temporary files a killed writer of ``path`` left behind."""
    for part in stale_parts(path):
        with contextlib.suppress(OSError):
            part.unlink()


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path`` at once.

    On any error the temporary file is removed, so no half-written result remains; an
    OS error becomes an OutputError naming ``path``. Temporary files of ``path`` that a
    killed writer left are removed first.
    """
    path = Path(path)
    remove_stale_parts(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=PART_SUFFIX,
                                   dir=path.parent)
    except OSError as exc:
        raise OutputError.from_os_error(str(path), exc) from None
    os.close(fd)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # an ordinary file's permissions, not mkstemp's 0600
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, WearsimError):
            raise OutputError.from_os_error(str(path), exc) from None
        raise


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically, flushed to disk before the rename."""
    path = Path(path)
    with atomic_path(path) as tmp:
        _write_file(tmp, data)
    return path


def _write_file(path: Path, data: bytes) -> None:
    """Write and flush one file (the single place where output bytes reach the disk)."""
    with open(path, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return write_bytes(path, text.encode("utf-8"))


_MEMORY_FILES = iter(range(1 << 62))


@contextlib.contextmanager
def _hdf5_update(path: str | Path):
    """The HDF5 file ``path`` opened for changes in a copy beside it (a kernel file copy;
    HDF5 then writes only what changes), flushed to disk and moved over ``path`` in one
    rename when the block ends; nothing changes if the block raises."""
    import h5py

    path = Path(path)
    with atomic_path(path) as tmp:
        shutil.copyfile(path, tmp)
        with h5py.File(tmp, "r+") as f:
            yield f
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())


@contextlib.contextmanager
def hdf5_output(path: str | Path, base: str | Path | None = None, **create: Any):
    """An HDF5 file built in memory and written to ``path`` atomically when the block ends.

    ``base``: an existing HDF5 file to start from (its whole content is read); when it is
    ``path`` itself (a step added to a run file) the file is changed in a copy beside it
    instead (:func:`_hdf5_update`). Nothing is written if the block raises.
    ``create``: file-creation options of a new file (``h5py.File`` keywords, e.g. its
    free-space strategy).
    """
    import h5py

    if base is not None and Path(base).resolve() == Path(path).resolve():
        with _hdf5_update(path) as f:
            yield f
        return
    name = f"<memory {next(_MEMORY_FILES)}>"
    if base is None:
        f = h5py.File(name, "w", driver="core", backing_store=False, **create)
    else:
        data = Path(base).read_bytes()  # the base is read in full: the disk is not touched
        fapl = h5py.h5p.create(h5py.h5p.FILE_ACCESS)
        fapl.set_fapl_core(backing_store=False)
        fapl.set_file_image(data)
        f = h5py.File(h5py.h5f.open(name.encode(), h5py.h5f.ACC_RDWR, fapl=fapl))
        del data
    try:
        yield f
        f.flush()
        image = f.id.get_file_image()
    finally:
        f.close()
    write_bytes(path, image)
