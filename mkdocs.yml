# `make docs`: the documentation site, built offline into site/ with every warning an error
site_name: eulerlab
site_description: Property-based verification and fitting toolkit for Euler angles
docs_dir: docs
site_dir: site
use_directory_urls: false  # pages as NAME.html: the site is read from disk (site/index.html), not served
strict: true
hooks:
  - docs/_hooks.py  # Sphinx roles in the docstrings shown as plain code
exclude_docs: |
  _hooks.py
theme:
  name: material
  font: false  # no web fonts: the site is built and read offline
  features:
    - navigation.sections
    - content.code.copy
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: false
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - Validate Python code: tutorials/validate-python.md
      - Validate C, JavaScript or any program: tutorials/validate-any-language.md
      - Fit rotation matrices: tutorials/fit-matrices.md
      - Fit vectors and series: tutorials/fit-vectors.md
      - The lock and its posteriors: tutorials/explore.md
      - Scale out with Dask: tutorials/dask.md
  - Failures and severities: failures.md
  - Conformance matrix: CONFORMANCE.md
  - The libraries: LIBRARIES.md
  - The exec protocol: PROTOCOL.md
  - The command line: cli.md
  - The core: core.md
  - Performance: performance.md
  - Architecture: ARCHITECTURE.md
  - API reference:
      - The core: api/core.md
      - Fitting: api/fitting.md
      - The property engine: api/properties.md
  - Changelog: changelog.md
