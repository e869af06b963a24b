# The docs site: `pip install '.[docs]' && mkdocs build --strict` (CI does, warnings are errors).
site_name: sidestep
site_description: Obstacle-avoiding motion of redundant manipulators with the GP-WADV method
docs_dir: docs
site_dir: site
theme:
  name: readthedocs
  navigation_depth: 3
exclude_docs: |
  hooks.py
hooks:
  - docs/hooks.py
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
validation:
  nav:
    omitted_files: info
  links:
    not_found: warn
    anchors: warn
nav:
  - Home: index.md
  - Tutorials:
      - The Controller in your own loop: tutorials/controller-loop.md
      - Your own URDF arm: tutorials/urdf-arm.md
      - Comparing methods on a suite: tutorials/compare-methods.md
  - The method:
      - The method, as specified: METHOD.md
      - Method notes: method-notes.md
      - Methods compared: comparison.md
      - The peer methods (NEO, mink): peers.md
      - The global planner: global-plan.md
      - Obstacle shapes: shapes.md
      - Self-collision: self-collision.md
  - Playing a plan on a robot: playback.md
  - Architecture: architecture.md
  - Contributing: contributing.md
  - API reference:
      - Overview: reference/index.md
      - Scenarios and planning: reference/planning.md
      - Robots: reference/robots.md
      - Obstacles: reference/obstacles.md
      - Methods and the controller: reference/control.md
      - Errors: reference/errors.md
