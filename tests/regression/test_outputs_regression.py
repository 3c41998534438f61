"""Refactor guard: every preset x every analysis and AFC method, recomputed through the API and
compared with the responses recorded before the round-two redesign (``data/``, written by
``harness.py``). Pins behaviour, not truth: the physics is checked against independent
references elsewhere (tests/core); these say that a restructuring changed no number beyond
``harness.RTOL`` relative and no text, status or shape.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402

PINNED = sorted(harness.DATA.glob("*.json"))


@pytest.fixture(scope="module")
def computed() -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for client in harness.client_of_app():
        for name in harness.preset_names(client):
            out[name] = harness.compute(client, name)
    return out


def test_every_preset_is_pinned(computed: dict[str, dict[str, Any]]) -> None:
    assert sorted(computed) == sorted(p.stem for p in PINNED)


@pytest.mark.parametrize("path", PINNED, ids=lambda p: p.stem)
def test_responses_unchanged(path: Path, computed: dict[str, dict[str, Any]]) -> None:
    expected = json.loads(path.read_text())
    actual = computed[path.stem]
    assert sorted(actual) == sorted(expected)
    problems = [f"{case}{d}" for case in expected
                for d in harness.differences(expected[case], actual[case])]  # fmt: skip
    assert not problems, "\n".join(problems[:40])
