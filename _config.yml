# Jupyter Book 1.x configuration. The notebooks are executed beforehand by
# `rl687 report` (papermill, into book/_generated/); the build only renders them.
title: "rl687 — a checked reproduction of n-step SARSA and one-step actor-critic"
author: the rl687 authors
copyright: ""
only_build_toc_files: true
exclude_patterns:
  - .venv
  - .venv/**
  - _build
  - _build/**
  - notebooks
  - notebooks/**
  - tests
  - tests/**
  - README.md
  # an execution's notebook while it runs, and a failed one kept for reading its error
  # (rl687/report/execution.py): not pages. Every builder reads this list, the site's
  # and the PDF's single page alike
  - book/_generated/.partial
  - book/_generated/.partial/**
  - book/_generated/.failed
  - book/_generated/.failed/**
  # tool caches that hold stray markdown (pytest writes .pytest_cache/README.md)
  - .pytest_cache
  - .pytest_cache/**
  - .ruff_cache
  - .ruff_cache/**
  - .rl687-cache
  - .rl687-cache/**
  - "**.ipynb_checkpoints"

execute:
  execute_notebooks: "off"

parse:
  myst_enable_extensions:
    - dollarmath
    - amsmath
    - colon_fence
    - deflist

bibtex_bibfiles:
  - book/references.bib

html:
  use_repository_button: false
  use_edit_page_button: false
  use_issues_button: false
  home_page_in_navbar: true

# No launch buttons: the report is read offline.
launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""
  deepnote_url: ""
  thebe: false

sphinx:
  extra_extensions:
    # A local copy of MathJax 3, so that formulas render without network access
    # (Sphinx otherwise loads MathJax from a CDN).
    - sphinx-mathjax-offline
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
    - sphinx.ext.viewcode
    # the report-pdf directive, and the PDF copied into the site (rl687/report/pdf.py)
    - rl687.report.pdf
  config:
    # Markdown outputs of the notebooks are MyST: tables, figures (glue:figure), roles
    nb_render_markdown_format: myst
    nitpicky: false
    html_show_copyright: false
    autodoc_typehints: description
    # A numpydoc "Attributes" section becomes fields of its class rather than
    # attribute entries of their own, which would collide with the entries autodoc
    # makes for the same names (NamedTuple fields, dataclass fields).
    napoleon_use_ivar: true
    # The section names of gymnasium's environment docstrings, written numpydoc
    # style (a heading underlined with dashes), render as headings of their own.
    napoleon_custom_sections:
      - Description
      - Action Space
      - Observation Space
      - Rewards
      - Starting State
      - Episode End
      - Information
      - Arguments
      - Version History
    # Jupyter Book's default extensions plus the ones above, without sphinx_thebe
    # (live code cells, which need a Binder server). Under Sphinx 7.4, sphinx_thebe's
    # inline `const THEBE_JS_URL = ...` script is emitted twice on every page, and
    # the second copy is a JavaScript error ("Identifier has already been declared").
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - myst_nb
      - jupyter_book
      - sphinx_comments
      - sphinx_external_toc
      - sphinx_design
      - sphinx_book_theme
      - sphinxcontrib.bibtex
      - sphinx-mathjax-offline
      - sphinx.ext.autodoc
      - sphinx.ext.napoleon
      - sphinx.ext.viewcode
      - rl687.report.pdf
    # The light/dark switch starts from the reader's system setting; without a
    # default the theme's script logs an "invalid theme mode" error on first visit.
    html_context:
      default_mode: auto
