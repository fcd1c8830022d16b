# Contributors: `pip install -e '.[lint]' pre-commit && pre-commit install`. The hooks run the ruff
# of the project's environment (the `lint` extra); .ci/run runs the same checks.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --fix
        language: system
        types: [python]
        files: ^(src|tests|benchmarks)/
      - id: ruff-format
        name: ruff format
        entry: ruff format
        language: system
        types: [python]
        files: ^(src|tests|benchmarks)/
