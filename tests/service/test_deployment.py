"""The deployment files keep their promises (no container engine or cluster runs here: see
README.md, "Deployment"): the compose file runs two API replicas, Redis, a Dask scheduler and
two Dask workers, every rjcalc one from the project's own image; every Kubernetes container has
a readiness and a liveness probe and resource limits, the API's on /readyz and /livez; every
RJCALC_ variable they set is a setting the service reads."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from rjcalc_service.config import Settings

ROOT = Path(__file__).resolve().parents[2]
COMPOSE = ROOT / "compose.yaml"
KUBERNETES = ROOT / "deploy" / "kubernetes"


def _manifests() -> list[dict[str, Any]]:
    return [
        doc
        for path in sorted(KUBERNETES.glob("*.yaml"))
        for doc in yaml.safe_load_all(path.read_text())
        if doc and doc.get("kind") != "Kustomization"
    ]


def _containers() -> list[dict[str, Any]]:
    workloads = [d for d in _manifests() if d["kind"] in ("Deployment", "StatefulSet")]
    return [c for w in workloads for c in w["spec"]["template"]["spec"]["containers"]]


def _known(name: str) -> bool:
    return name.removeprefix("RJCALC_").lower() in Settings.model_fields


def test_compose_runs_the_replicas_redis_and_the_dask_cluster_from_the_image() -> None:
    services = yaml.safe_load(COMPOSE.read_text())["services"]
    assert sorted(services) == sorted(
        ["api-1", "api-2", "redis", "dask-scheduler", "dask-worker-1", "dask-worker-2"]
    )
    rjcalc = [name for name in services if name != "redis"]
    assert {services[name]["image"] for name in rjcalc} == {"rjcalc:latest"}
    assert all(services[name]["build"] == "." for name in rjcalc)
    assert services["dask-scheduler"]["command"][:2] == ["dask", "scheduler"]
    for worker in ("dask-worker-1", "dask-worker-2"):
        command = services[worker]["command"]
        assert command[:3] == ["dask", "worker", "tcp://dask-scheduler:8786"]
        _runs_the_service(command, services[worker]["environment"])
    for api in ("api-1", "api-2"):
        env = services[api]["environment"]
        assert env["RJCALC_REDIS_URL"] == "redis://redis:6379/0"
        assert all(_known(name) for name in env), env
        assert services[api]["depends_on"]["redis"]["condition"] == "service_healthy"


def _runs_the_service(command: list[str], environment: dict[str, str]) -> None:
    """A Dask worker that can run the service's tasks: the service preloaded (its pool of
    computing processes), and not daemonic (which could start no such process)."""
    assert command[command.index("--preload") + 1] == "rjcalc_service.dask_tasks"
    assert environment["DASK_DISTRIBUTED__WORKER__DAEMON"] == "False"


def test_kubernetes_dask_workers_run_the_service() -> None:
    (worker,) = [c for c in _containers() if c.get("command", [])[:2] == ["dask", "worker"]]
    _runs_the_service(worker["command"], {e["name"]: e["value"] for e in worker["env"]})


def test_every_kubernetes_container_has_probes_and_limits() -> None:
    containers = _containers()
    assert {c["name"] for c in containers} == {"api", "redis", "scheduler", "worker"}
    for container in containers:
        assert "readinessProbe" in container and "livenessProbe" in container, container["name"]
        limits = container["resources"]["limits"]
        assert {"cpu", "memory"} <= set(limits), container["name"]


def test_the_api_is_ready_on_readyz_alive_on_livez_and_replicated() -> None:
    api = next(d for d in _manifests() if d["metadata"]["name"] == "rjcalc-api")
    assert api["spec"]["replicas"] >= 2
    (container,) = api["spec"]["template"]["spec"]["containers"]
    assert container["readinessProbe"]["httpGet"]["path"] == "/readyz"
    assert container["livenessProbe"]["httpGet"]["path"] == "/livez"
    env = {item["name"]: item["value"] for item in container["env"]}
    assert env["RJCALC_REDIS_URL"].startswith("redis://") and all(_known(n) for n in env)
    kustomization = yaml.safe_load((KUBERNETES / "kustomization.yaml").read_text())
    listed = {KUBERNETES / name for name in kustomization["resources"]}
    assert listed == set(KUBERNETES.glob("*.yaml")) - {KUBERNETES / "kustomization.yaml"}
