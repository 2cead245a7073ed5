"""Writing files atomically: every output of the toolkit goes into a temporary sibling and
is renamed into place, so an interrupted run leaves the previous complete file (or none),
never a truncated one. ``check_output`` validates an output path before any work;
``read_toml`` reads the input files (parameters, gains, trajectories).

Examples
--------
>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> write_text(d / "a.txt", "hello") == d / "a.txt", (d / "a.txt").read_text()
(True, 'hello')
"""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path

# tempfile and shutil are imported where a file is written: a command that writes nothing
# (``fjm simulate`` without --out) does not load tempfile and the random it loads (~4.5 ms
# of a start)

__all__ = ["cache_root", "write_text", "write_bytes", "replacing", "replacing_dir", "check_output",
           "read_toml", "input_path"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def replacing(path: Path):
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    Parameters
    ----------
    path : str or pathlib.Path
        The file to replace.

    Yields
    ------
    pathlib.Path
        The temporary file to write (removed on an error).
    """
    import tempfile
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as err:                   # named by the file asked for, not a temporary
        raise OSError(err.errno, f"cannot write {path}: {err.strerror}") from None
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())        # as an ordinary new file, not mkstemp's 0600
        try:
            os.replace(tmp, path)
        except OSError as err:
            raise OSError(err.errno, f"cannot write {path}: {err.strerror}") from None
    except OSError as err:
        if str(tmp) in str(err):
            raise OSError(err.errno, f"cannot write {path}: {err.strerror}") from None
        raise
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def cache_root() -> Path:
    """Where fjmodel keeps what it computes once per machine (compiled closed loops,
    derived models, ``fjm check-c``'s reference runs, simplified equations, parsed URDFs):
    ``FJMODEL_CACHE``, else ~/.cache/fjmodel; each entry keyed by what made it, so a stale
    one is never read.

    Returns
    -------
    pathlib.Path
    """
    import os
    return Path(os.environ.get("FJMODEL_CACHE") or Path.home() / ".cache" / "fjmodel")


def write_text(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (a reader sees the old file or the new one).

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    text : str
        Its contents.

    Returns
    -------
    pathlib.Path
    """
    with replacing(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_bytes(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    data : bytes
        Its contents.

    Returns
    -------
    pathlib.Path
    """
    with replacing(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


@contextlib.contextmanager
def replacing_dir(path: Path):
    """Yield a temporary directory beside ``path``; on success it replaces ``path`` whole
    (the old one is removed only once the new one is complete).

    Parameters
    ----------
    path : str or pathlib.Path
        The folder to replace.

    Yields
    ------
    pathlib.Path
        The temporary folder to fill.
    """
    import shutil
    import tempfile
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    try:
        yield tmp
        old = None
        if path.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{path.name}.old.", dir=path.parent))
            os.replace(path, old / "x")
        os.replace(tmp, path)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def check_output(path: str | Path, suffixes: tuple[str, ...], what: str) -> Path:
    """``path`` as a Path if its suffix is allowed and its folder exists and is writable;
    otherwise a ``ValueError`` naming the option, the path and what is allowed.

    Parameters
    ----------
    path : str or pathlib.Path
        The output file.
    suffixes : tuple of str
        The allowed suffixes (``(".csv", ".npz")``).
    what : str
        The option's name, for the error.

    Returns
    -------
    pathlib.Path
    """
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise ValueError(f"{what} {path}: allowed suffixes {', '.join(suffixes)}")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise ValueError(f"{what} {path}: the folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise ValueError(f"{what} {path}: the folder {parent} is not writable")
    if p.is_dir():
        raise ValueError(f"{what} {path}: is a folder, not a file")
    return p


def input_path(path, what: str = "file") -> Path:
    """``path`` as a Path, or a ``ValueError`` naming what was given instead of a path.

    Parameters
    ----------
    path : str or os.PathLike
        An input file's path.
    what : str, optional
        Who asks, for the error.

    Returns
    -------
    pathlib.Path
    """
    if isinstance(path, bytes) or not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"{what}: expected a file path (str or pathlib.Path); got "
                         f"{type(path).__name__}")
    return Path(path)


def read_toml(path) -> dict:
    """The parsed TOML file at ``path``: a ``ValueError`` naming the file for text that is
    not UTF-8 or not TOML, ``OSError`` for a file that cannot be read.

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file.

    Returns
    -------
    dict
    """
    if sys.version_info >= (3, 11):      # imported here: a command that reads no file
        import tomllib                   # never pays for it
    else:                                                # pragma: no cover
        import tomli as tomllib
    path = input_path(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a UTF-8 text file") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{path}: not valid TOML ({err})") from None
