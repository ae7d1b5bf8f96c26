# pre-commit hooks (pip install pre-commit; pre-commit install): the same checks as scripts/lint.sh, run with the
# tools of the project's virtual environment and Debian's clang-format.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: .venv/bin/ruff check --fix
        language: system
        types_or: [python, pyi]
        exclude: ^python/seaic/_core\.pyi$
      - id: ruff-format
        name: ruff format
        entry: .venv/bin/ruff format
        language: system
        types_or: [python, pyi]
        exclude: ^python/seaic/_core\.pyi$
      - id: mypy
        name: mypy
        entry: .venv/bin/mypy
        language: system
        pass_filenames: false
        types: [python]
      - id: clang-format
        name: clang-format
        entry: clang-format -i
        language: system
        types_or: [c++]
