# syntax=docker/dockerfile:1
# rjcalc REST service. Build and run (see README.md, "Container"):
#   docker build -t rjcalc .
#   docker run --rm -p 8000:8000 -e RJCALC_WORKERS=4 rjcalc
# Dependencies are the pinned versions of requirements/service.lock (`make lock` regenerates it).

# ---- builder: every wheel the service needs, rjcalc's own included -------------------------
FROM python:3.11.7-slim-bookworm AS builder
ENV PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PIP_NO_CACHE_DIR=1
WORKDIR /build
COPY requirements/service.lock /wheels/service.lock
RUN pip wheel --wheel-dir /wheels --requirement /wheels/service.lock
COPY pyproject.toml README.md ./
COPY src/ src/
COPY service/ service/
RUN pip wheel --wheel-dir /wheels --no-deps .

# ---- runtime: the installed wheels, no compilers, no build tools, a non-root user -----------
FROM python:3.11.7-slim-bookworm
ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PIP_NO_CACHE_DIR=1 \
    OPENBLAS_NUM_THREADS=1 \
    OMP_NUM_THREADS=1 \
    WEB_CONCURRENCY=1 \
    MPLCONFIGDIR=/tmp/matplotlib \
    NUMBA_CACHE_DIR=/tmp/numba \
    RJCALC_CACHE_DIR=/tmp/rjcalc-cache
# NUMBA_CACHE_DIR: the compiled transient's kernels are cached there (site-packages is read-only
# and the user has no home): compiled once per container (the warm-up does it), then loaded.
# RJCALC_CACHE_DIR: the finite film's force tables (rjcalc.film.database), one per L/D, solved
# on the first request with that L/D (about 10 s on one core), then read from there.
# One BLAS thread per worker (rjcalc's matrices are small: threads only contend). One server
# process (WEB_CONCURRENCY, read by uvicorn): it computes in RJCALC_WORKERS worker processes
# (default one per core), and sweep/optimisation jobs live in the process that started them
# unless RJCALC_REDIS_URL names a Redis that every replica shares (compose.yaml).
RUN groupadd --system --gid 10001 rjcalc \
    && useradd --system --uid 10001 --gid 10001 --no-create-home --shell /usr/sbin/nologin rjcalc
RUN --mount=type=bind,from=builder,source=/wheels,target=/wheels \
    pip install --no-index --find-links=/wheels --requirement /wheels/service.lock rjcalc
USER 10001:10001
WORKDIR /tmp
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
    CMD ["python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/livez', timeout=4)"]
# --no-access-log: the service writes its own JSON access line per request (no second one)
CMD ["uvicorn", "rjcalc_service.main:app", "--host", "0.0.0.0", "--port", "8000", "--no-access-log"]
