# The documentation site: `.venv/bin/mkdocs build --strict` (scripts/test.sh builds it with warnings as errors into
# build/site), `.venv/bin/mkdocs serve` to read it locally.
site_name: seaic
site_description: A Safety- and Energy-Aware Impedance Controller for collaborative robots
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - toc.follow
    - content.code.copy
nav:
  - Getting started: index.md
  - The law: controller.md
  - Safety: safety.md
  - Robots: robots.md
  - Experiments: experiments.md
  - Campaigns: campaign.md
  - On a robot: hardware.md
  - Looking at a run: viewer.md
  - A learning environment: gym.md
  - Results: results.md
  - API reference: api.md
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            allow_inspection: false  # the compiled core is read from its stubs (python/seaic/_core.pyi)
            docstring_style: null    # the docstrings are prose, not Google or NumPy sections
            show_source: false
            show_root_heading: true
            heading_level: 3
            merge_init_into_class: true
