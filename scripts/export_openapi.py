"""Write ``openapi/openapi.json``, the service's OpenAPI document, from ``create_app()``.

Run ``make openapi`` (or ``python scripts/export_openapi.py``) after changing a route or schema;
``tests/service/test_openapi_is_current.py`` fails while the checked-in file is out of date.

The document is written in FastAPI's own key order, not sorted: sorting would reorder the
properties of every schema and so the fields of the generated clients. The app is built with the
default settings, not the environment's, so the file does not depend on who runs the export.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OPENAPI_PATH = ROOT / "openapi" / "openapi.json"
INDENT = 2


def render_openapi() -> str:
    """The OpenAPI document as the exact text of ``openapi/openapi.json`` (trailing newline)."""
    from rjcalc_service.config import Settings
    from rjcalc_service.main import create_app

    # An env prefix nobody sets: the defaults, whatever RJCALC_* variables the caller has.
    defaults = Settings(_env_prefix="RJCALC_EXPORT_IGNORES_THE_ENVIRONMENT_")
    document = create_app(defaults).openapi()
    return json.dumps(document, indent=INDENT, ensure_ascii=False, allow_nan=False) + "\n"


def main() -> int:
    OPENAPI_PATH.parent.mkdir(parents=True, exist_ok=True)
    OPENAPI_PATH.write_text(render_openapi(), encoding="utf-8")
    print(f"wrote {OPENAPI_PATH.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    sys.exit(main())
