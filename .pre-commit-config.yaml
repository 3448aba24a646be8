# The checks CI runs (tests/test_lint.py, tests/test_docs.py), run locally on commit: pre-commit install
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check --fix
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: ruff format
        language: system
        types: [python]
      - id: mypy
        name: mypy (warpevo/, tools/)
        entry: mypy
        language: system
        pass_filenames: false
        types: [python]
      - id: gendocs
        name: generated docs are fresh
        entry: python tools/gendocs.py --check
        language: system
        pass_filenames: false
        files: ^(warpevo/config\.py|warpevo/log/schemas\.py|tools/bad_inputs\.py|tools/gendocs\.py|docs/)
