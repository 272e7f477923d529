# pre-commit hooks (`pre-commit install` once, in the activated .venv): ruff with the
# settings of pyproject.toml, and the source notebooks stored without outputs.
#
# The hooks run the pinned tools of requirements.txt from the environment
# (`language: system`), so they need no download and match `make test`.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types_or: [python, pyi, jupyter]
        require_serial: true
      - id: ruff-format
        name: ruff format
        entry: ruff format --force-exclude
        language: system
        types_or: [python, pyi, jupyter]
        require_serial: true
      - id: nbstripout
        name: strip the outputs of the source notebooks
        # the cell ids stay: nbstripout would otherwise renumber them
        entry: nbstripout --keep-id
        language: system
        files: ^notebooks/.*\.ipynb$
