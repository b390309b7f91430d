# The documentation site: `mkdocs build --strict` (CI) writes it to site/;
# `mkdocs serve` shows it while you edit. Every page in docs/ is in the nav below
# (tests/test_docs_site.py checks both ways).
site_name: parafill
site_description: >-
  Parachute inflation: fill time, fill distance and opening loads by the seed
  mass-balance model and the established handbook methods.
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            # The docstrings are reStructuredText with Sphinx roles; the extension
            # turns them into Markdown and cross-references at build time.
            extensions:
              - docsite/sphinx_roles.py
            docstring_style: null
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            show_if_no_docstring: false
            merge_init_into_class: true
hooks:
  # docs/<page>.md mentions become links to the page
  - docsite/hooks.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - User guide:
      - Case files: case-files.md
      - Methods and their registry: methods.md
      - The seed model: seed-model.md
      - Canopy catalogue: catalogue.md
      - Effective porosity: porosity.md
      - Knacke: knacke.md
      - Pflanz: pflanz.md
      - Drag-area growth: drag-area-growth.md
      - Reefing: reefing.md
      - Two bodies on an elastic riser: two-body.md
      - The design load: design-load.md
      - Release, descent, envelope and wind: descent.md
      - The C-9 compared: comparison-c9.md
      - Batch, sweeps and Monte Carlo: batch-sweep-montecarlo.md
      - Reports and histories: report.md
      - OpenRocket: openrocket.md
      - RocketPy: rocketpy.md
      - LS-DYNA FSI deck: dyna.md
      - Validation: validation.md
      - Reconstruct and calibrate: reconstruct.md
      - Performance: performance.md
      - Architecture, the layers: architecture.md
  - API reference:
      - api/index.md
      - Cases: api/inputs.md
      - Results: api/results.md
      - Method registry: api/methods.md
      - Predictions: api/pipeline.md
      - Physics models: api/models.md
      - Solvers: api/solve.md
      - Many cases: api/many.md
      - Files and units: api/io.md
      - Measured records: api/records.md
      - Calibration: api/calibrate.md
      - OpenRocket and RocketPy: api/interop.md
      - Errors, atmosphere, catalogue: api/support.md
