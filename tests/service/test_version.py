"""The model version (cache keys, ETags) covers everything that shapes a response: the core's
sources, the service's sources (the request mapping, the response models, the renderings) and
the package version. A change of any of them must change it, or a client revalidating with
``If-None-Match`` would get 304 for a body the new code no longer gives."""

from __future__ import annotations

import shutil
from pathlib import Path

import rjcalc
import rjcalc_service
from rjcalc_service import version

CORE = Path(rjcalc.__file__).parent
SERVICE = Path(rjcalc_service.__file__).parent


def test_the_version_digests_the_core_and_the_service_with_the_package_version() -> None:
    assert version.SOURCE_ROOTS == (CORE, SERVICE)
    assert version.MODEL_VERSION == version.model_version(
        version.SOURCE_ROOTS, version.package_version()
    )
    assert version.MODEL_VERSION.startswith(version.package_version() + "+")


def test_a_change_of_a_service_source_is_a_new_version(tmp_path: Path) -> None:
    service = tmp_path / SERVICE.name
    shutil.copytree(SERVICE, service, ignore=shutil.ignore_patterns("__pycache__"))
    before = version.model_version((CORE, service), "1.0")
    assert version.model_version((CORE, service), "1.0") == before  # deterministic

    schema = service / "schemas" / "afc.py"  # a nested module counts too
    schema.write_text(schema.read_text() + "\n# a changed response mapping\n")
    changed = version.model_version((CORE, service), "1.0")
    assert changed != before

    (service / "routes" / "new_route.py").write_text('"""A new module."""\n')
    assert version.model_version((CORE, service), "1.0") not in {before, changed}


def test_a_change_of_the_core_or_the_package_version_is_a_new_version(tmp_path: Path) -> None:
    core = tmp_path / CORE.name
    shutil.copytree(CORE, core, ignore=shutil.ignore_patterns("__pycache__"))
    before = version.model_version((core, SERVICE), "1.0")
    assert version.model_version((core, SERVICE), "1.1") != before
    (core / "model.py").write_text((core / "model.py").read_text() + "\n# a changed model\n")
    assert version.model_version((core, SERVICE), "1.0") != before
