# rjcalc as an internal service: two API replicas sharing Redis, studies on a Dask cluster.
#   docker compose up --build          (README.md, "Deployment: compose")
# Every rjcalc service runs the project's own image (the Dockerfile): the API replicas run its
# default command (uvicorn), the Dask scheduler and workers run the `dask scheduler` and
# `dask worker` commands of the `distributed` package that the image installs. Redis is
# Debian's Redis 7.0 in the official image, in memory with an append-only file, bounded.
name: rjcalc

x-rjcalc-image: &rjcalc-image
  image: rjcalc:latest
  build: .
  restart: unless-stopped

x-api: &api
  <<: *rjcalc-image
  environment:
    RJCALC_REDIS_URL: redis://redis:6379/0
    RJCALC_DASK_SCHEDULER: tcp://dask-scheduler:8786
    RJCALC_WORKERS: "2"
  depends_on:
    redis:
      condition: service_healthy
    dask-scheduler:
      condition: service_started
  deploy:
    resources:
      limits: {cpus: "2", memory: 2g}

x-dask-worker: &dask-worker
  <<: *rjcalc-image
  # the preload starts the worker's own pool of computing processes (rjcalc_service.dask_tasks),
  # which a daemonic worker process cannot have: hence DAEMON=False
  command: ["dask", "worker", "tcp://dask-scheduler:8786", "--nworkers", "1", "--nthreads", "1",
            "--preload", "rjcalc_service.dask_tasks", "--no-dashboard"]
  environment:
    DASK_DISTRIBUTED__WORKER__DAEMON: "False"
  depends_on: [dask-scheduler]
  healthcheck: {disable: true}  # the image's check calls the API on :8000; a worker has none
  deploy:
    resources:
      limits: {cpus: "1", memory: 2g}

services:
  api-1:
    <<: *api
    ports: ["127.0.0.1:8001:8000"]
  api-2:
    <<: *api
    ports: ["127.0.0.1:8002:8000"]

  redis:
    image: redis:7.0-bookworm
    command: ["redis-server", "--appendonly", "yes", "--save", "",
              "--maxmemory", "512mb", "--maxmemory-policy", "volatile-lru"]
    volumes: [redis-data:/data]
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 3s
      retries: 10
    restart: unless-stopped

  dask-scheduler:
    <<: *rjcalc-image
    command: ["dask", "scheduler", "--port", "8786", "--no-dashboard"]
    healthcheck:
      test: ["CMD", "python", "-c", "import socket; socket.create_connection(('127.0.0.1', 8786), 3)"]
      interval: 10s
      timeout: 5s
  dask-worker-1: *dask-worker
  dask-worker-2: *dask-worker

volumes:
  redis-data:
