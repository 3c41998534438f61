"""The model version: what the cache keys and ETags say a response was computed by.

A response is shaped by the core (the numbers) and by this package (the mapping of requests onto
the core, the response models, the renderings), so the version digests the sources of both, with
the package version: any change of either is a new model, and a client's ``If-None-Match`` from
before the change no longer gets a 304 with an outdated body.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
from collections.abc import Iterable
from pathlib import Path

import rjcalc

#: The packages whose sources shape a response: the core and this service.
SOURCE_ROOTS = (Path(rjcalc.__file__).parent, Path(__file__).parent)


def package_version() -> str:
    """The installed distribution's version ("0" when run from an uninstalled tree)."""
    try:
        return importlib.metadata.version("rjcalc")
    except importlib.metadata.PackageNotFoundError:
        return "0"


def model_version(roots: Iterable[Path], version: str) -> str:
    """``version`` plus a digest of every Python source under ``roots`` (names and contents)."""
    digest = hashlib.sha256()
    for root in roots:
        for path in sorted(root.rglob("*.py")):
            digest.update(f"{root.name}/{path.relative_to(root).as_posix()}\0".encode())
            digest.update(path.read_bytes())
            digest.update(b"\0")
    return f"{version}+{digest.hexdigest()[:12]}"


MODEL_VERSION = model_version(SOURCE_ROOTS, package_version())
