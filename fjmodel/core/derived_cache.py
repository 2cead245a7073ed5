"""A disk cache of symbolic derivations: a spatial robot's equations of motion (the Panda's
take a second to derive, and every process that builds its model derives them again: each
test worker, each example, each ``fjm`` command).

``disk_cached(namespace, key, derive)`` returns ``derive()``'s value, read back from
``files.cache_root()`` / derived when the same derivation was made before. The file is
keyed by the digest of ``key``, of the CasADi version and of every source file of
``fjmodel.core`` (a change to the code that derives never reads an old result). The value
(dicts, lists, tuples and dataclasses holding CasADi SX expressions and Functions, or
plain arrays: the reference runs of ``fjm check-c``, keyed by every source of fjmodel,
``package_sources``) is stored as its skeleton (pickled) and every SX and Function in one
CasADi serializer, so the expressions keep their shared symbols: an SX built later from
two of them (a Jacobian of a position in the joint angles) is the same as from the
derivation itself. A value holding anything else of CasADi (MX) is not cached. An
unreadable or unwritable cache costs time, never a result.
"""

from __future__ import annotations

import dataclasses
import hashlib
import pickle
from enum import Enum
from functools import lru_cache
from pathlib import Path

import casadi as ca
import numpy as np

__all__ = ["disk_cached", "package_sources"]

#: bump when the stored layout changes
FORMAT = 1


class _Uncacheable(Exception):
    pass


#: what is stored as itself (no CasADi expression can hide in it)
_PLAIN = (bool, int, float, complex, str, bytes, Enum, np.ndarray, np.generic, ca.DM)


@dataclasses.dataclass(frozen=True)
class _Ref:
    kind: str            # "sx" or "fn"
    index: int


@dataclasses.dataclass(frozen=True)
class _Object:
    cls: type
    state: dict


def disk_cached(namespace: str, key: bytes, derive, code: tuple = ()):
    """``derive()``, or its value stored under (``namespace``, ``key``) by an earlier call.

    Parameters
    ----------
    namespace : str
        What is derived (the file's prefix).
    key : bytes
        Everything the derivation reads besides the code (its arguments' contents).
    derive : callable
        Makes the value when none is stored.
    code : tuple of str, optional
        Source files beyond ``fjmodel.core``'s that the derivation runs (a law's module):
        their contents are part of the key.
    """
    from ..files import cache_root
    digest = hashlib.sha256(b"%d\n%s\n%s\n%s\n%s\n" % (
        FORMAT, ca.__version__.encode(), _sources(), _files(tuple(code)),
        namespace.encode()) + key)
    path = cache_root() / "derived" / f"{namespace}-{digest.hexdigest()[:24]}.bin"
    try:
        return _load(path.read_bytes())
    except Exception:            # absent, unreadable or from another layout: derive it
        pass
    value = derive()
    try:
        data = _dump(value)
    except _Uncacheable:
        return value
    try:
        from ..files import write_bytes
        path.parent.mkdir(parents=True, exist_ok=True)
        write_bytes(path, data)
    except OSError:
        pass                     # an unwritable cache costs time, never a result
    return value


@lru_cache(maxsize=1)
def _sources() -> bytes:
    """The digest of every source file of ``fjmodel.core`` (what a derivation runs)."""
    h = hashlib.sha256()
    for f in sorted(Path(__file__).resolve().parent.glob("*.py")):
        h.update(f.name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest().encode()


#: the fjmodel package: a file in it is keyed by its path inside it, so a checkout and an
#: installed wheel of the same sources share their entries
_PACKAGE = Path(__file__).resolve().parents[1]


@lru_cache(maxsize=64)
def _files(paths: tuple) -> bytes:
    h = hashlib.sha256()
    for f in sorted({Path(p).resolve() for p in paths}):
        try:
            name = f.relative_to(_PACKAGE).as_posix()
        except ValueError:
            name = str(f)
        h.update(name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest().encode()


def package_sources() -> tuple:
    """Every source file of the fjmodel package (the ``code`` of a value that runs any of
    it: a simulation)."""
    return tuple(sorted(str(f) for f in _PACKAGE.rglob("*.py")
                        if "__pycache__" not in f.parts))


def _dump(value) -> bytes:
    sx, fns = [], []
    skeleton = _flatten(value, sx, fns)
    s = ca.StringSerializer()
    s.pack(sx)
    s.pack(fns)
    return pickle.dumps((skeleton, s.encode()), protocol=pickle.HIGHEST_PROTOCOL)


def _load(data: bytes):
    skeleton, encoded = pickle.loads(data)
    d = ca.StringDeserializer(encoded)
    sx, fns = d.unpack(), d.unpack()
    return _unflatten(skeleton, {"sx": list(sx), "fn": list(fns)})


def _flatten(obj, sx: list, fns: list):
    if isinstance(obj, ca.SX):
        sx.append(obj)
        return _Ref("sx", len(sx) - 1)
    if isinstance(obj, ca.Function):
        fns.append(obj)
        return _Ref("fn", len(fns) - 1)
    if isinstance(obj, (ca.MX, ca.SXElem)):
        raise _Uncacheable(type(obj).__name__)
    if isinstance(obj, dict):
        return {k: _flatten(v, sx, fns) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_flatten(v, sx, fns) for v in obj]
    if isinstance(obj, tuple) and type(obj) is tuple:
        return tuple(_flatten(v, sx, fns) for v in obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type) and hasattr(obj, "__dict__"):
        return _Object(type(obj), {k: _flatten(v, sx, fns) for k, v in vars(obj).items()})
    if obj is None or isinstance(obj, _PLAIN):
        return obj               # pickled as they are
    raise _Uncacheable(type(obj).__name__)          # it might hold an SX: not cached


def _unflatten(obj, parts: dict):
    if isinstance(obj, _Ref):
        return parts[obj.kind][obj.index]
    if isinstance(obj, dict):
        return {k: _unflatten(v, parts) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_unflatten(v, parts) for v in obj]
    if isinstance(obj, tuple) and type(obj) is tuple:
        return tuple(_unflatten(v, parts) for v in obj)
    if isinstance(obj, _Object):
        out = object.__new__(obj.cls)
        out.__dict__.update({k: _unflatten(v, parts) for k, v in obj.state.items()})
        return out
    return obj
