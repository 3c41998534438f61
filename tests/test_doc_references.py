"""Every document the project points to is in the repository.

Users read the README, the docs, the OpenAPI document, the code's docstrings and the preset
descriptions; each reference there to a Markdown file or a path under ``docs/`` must name a
file that exists here, and none may send them to a design brief they cannot read.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Where users and maintainers read references.
SOURCES = ["README.md", "docs", "src", "service", "examples", "benchmarks", "openapi", "tests"]
SUFFIXES = {".md", ".py", ".json"}
#: A path-like token ending in .md (``docs/physics.md``, ``benchmarks/README.md``, ``REPORT.md``).
MARKDOWN_REFERENCE = re.compile(r"(?<![\w/.-])((?:[\w.-]+/)*[\w.-]+\.md)\b")
#: Names of documents that live outside the repository and must not be cited.
OUTSIDE = ("DESIGN" + ".md", "DESIGN §", "shared/")  # split: this list is no reference


def _files(sources: list[str] = SOURCES) -> list[Path]:
    out: list[Path] = []
    for name in sources:
        path = ROOT / name
        if path.is_file():
            out.append(path)
        else:
            out += [p for p in path.rglob("*") if p.suffix in SUFFIXES and ".venv" not in p.parts]
    return [p for p in out if p != Path(__file__).resolve()]


def _exists(reference: str, where: Path) -> bool:
    """A reference resolves relative to its file, to the repository root, or (a bare file
    name) to any file of that name in the repository."""
    candidates = [where.parent / reference, ROOT / reference]
    if "/" not in reference:
        candidates += list(ROOT.glob(f"**/{reference}"))
    return any(c.is_file() for c in candidates)


def test_every_markdown_reference_exists() -> None:
    missing = [
        f"{path.relative_to(ROOT)}: {ref}"
        for path in _files([s for s in SOURCES if s != "tests"])  # tests name temporary files
        for ref in MARKDOWN_REFERENCE.findall(path.read_text(errors="replace"))
        if not _exists(ref, path)
    ]
    assert not missing, "references to files that do not exist:\n" + "\n".join(missing)


def test_nothing_points_outside_the_repository() -> None:
    found = [
        f"{path.relative_to(ROOT)}:{n}: {line.strip()[:100]}"
        for path in _files()
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1)
        if any(name in line for name in OUTSIDE)
    ]
    assert not found, "references to documents outside the repository:\n" + "\n".join(found)
