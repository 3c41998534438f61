"""Every setting the service reads from the environment is documented in the README."""

import pathlib

from rjcalc_service.config import Settings

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"


def test_every_setting_is_in_the_readme() -> None:
    text = README.read_text(encoding="utf-8")
    missing = [f"RJCALC_{name.upper()}" for name in Settings.model_fields
               if f"RJCALC_{name.upper()}" not in text]  # fmt: skip
    assert not missing, f"document these in README.md, section Settings: {missing}"
