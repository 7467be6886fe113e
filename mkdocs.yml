site_name: servotwin
site_description: Flight-control servo actuators (EHSA, EMA), their full nonlinear models and the equivalent two-input mass-spring-damper
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy

nav:
  - Home: index.md
  - Tutorials:
      - Working in a notebook: tutorials/notebook.md
      - From datasheet to validity map: tutorials/datasheet-to-validity.md
      - Designing a loop: tutorials/loop-design.md
      - Calibrating a monitor and tracking health: tutorials/monitoring.md
      - Exporting an FMU: tutorials/fmu.md
  - Reference:
      - API: api.md
      - Parameters: parameters.md
      - The models: models.md
  - Guides:
      - Design studies on real actuators: design.md
      - Monitoring real actuators: monitoring.md
      - FMUs and the on-board monitor: fmu.md
      - Robustness: robustness.md
      - Performance: performance.md
      - Mutation testing: mutation.md

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - markdown-exec
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            filters: ["!^_"]
            heading_level: 3
            merge_init_into_class: true
