# Documentation site: `make docs` (strict build into site/), `make docs-check` (plus headless Chromium).
# Needs the docs extra: mkdocs-material, mkdocstrings[python], mkdocs-gen-files, django-static-mathjax.
site_name: rigidspin
site_description: Closed-form rotational motion of rigid bodies under constant torques
docs_dir: docs
site_dir: site
use_directory_urls: false   # the built site also works opened from disk (file://)
strict: true
exclude_docs: |
  /examples/
  /docgen.py
  /gen_pages.py
  /check_site.py
  /hooks.py
  /griffe_roles.py

theme:
  name: material
  font: false               # no web fonts from outside: the site builds and reads offline
  features:
    - navigation.sections
    - content.code.copy

nav:
  - Getting started: index.md
  - Tutorials:
      - Galileo spin-up analysis: tutorials/spinup_galileo.md
      - Validating an integrator: tutorials/validate_integrator.md
      - Monte Carlo dispersion: tutorials/monte_carlo.md
      - Maneuver timelines and burn planning: tutorials/timelines.md
      - Using rigidspin from Orekit and SPICE: tutorials/orekit_spice.md
  - Theory:
      - theory/index.md
      - Sphere (Romano Sec. 3): theory/sphere.md
      - Axisymmetric body (Romano Thms 2-5): theory/axisymmetric.md
      - Euler-Poinsot (torque-free): theory/euler_poinsot.md
      - Spin-up rates (Tsiotras & Longuski): theory/spinup.md
      - Attitude and velocity (Beck & Longuski): theory/thrusting.md
  - Reference:
      - Case and result formats: reference/formats.md
      - Command line: reference/cli.md
      - API: reference/api/index.md
  - Accuracy: accuracy.md
  - Speed: speed.md

# the generated API pages in the navigation (docs/hooks.py)
hooks:
  - docs/hooks.py

plugins:
  - search
  - gen-files:
      scripts:
        - docs/gen_pages.py
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: false
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            heading_level: 2
            # the docstrings' Sphinx roles (:func:`x`) as cross-references (docs/griffe_roles.py)
            extensions:
              - docs/griffe_roles.py:SphinxRoles

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: [".", "docs"]
      check_paths: true

extra_javascript:
  - javascripts/mathjax-config.js
  - javascripts/mathjax/tex-svg.js
