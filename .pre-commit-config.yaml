# The code checks itself (issue 21 item 6): `pre-commit install` runs these on every commit, and
# `.ci/run` runs them on every file (`pre-commit run --all-files`) before the tests. Local hooks: the
# ruff and mypy of the `test` extra (pinned in pyproject.toml), no download; rules in pyproject.toml.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check (lint, pyproject.toml [tool.ruff.lint])
        entry: ruff check
        language: system
        types: [python]
        files: ^(wear|mesh|fem|cases)/
      - id: ruff-format
        name: ruff format --check (pyproject.toml [tool.ruff.format]; `ruff format` rewrites)
        entry: ruff format --check
        language: system
        types: [python]
        files: ^(wear|mesh|fem|cases)/
      - id: mypy
        name: mypy (pyproject.toml [tool.mypy])
        entry: mypy
        language: system
        pass_filenames: false
        types: [python]
        files: ^(wear|mesh|fem|cases)/
