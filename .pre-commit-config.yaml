# `pre-commit install` once; then every commit runs the checks `make lint` and `make typecheck`
# run, with the tools of the project's venv (`make install`): local hooks, nothing is fetched.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        entry: .venv/bin/ruff format --check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: mypy
        name: mypy
        # the whole configured set ([tool.mypy] files), not just the changed files: a change can
        # break the types of the modules that use it
        entry: .venv/bin/mypy
        language: system
        types_or: [python, pyi]
        pass_filenames: false
