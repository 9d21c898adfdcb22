site_name: exo-gym
site_description: Walking with exoskeletons as Gymnasium environments, with exact trajectory-optimisation experts
repo_url: https://github.com/exo-gym/exo-gym
docs_dir: docs
site_dir: site
strict: true
exclude_docs: hooks.py
theme:
  name: material
  features: [navigation.sections, content.code.copy]
hooks: [docs/hooks.py]
markdown_extensions:
  - tables
  - admonition
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            members_order: source
nav:
  - Getting started: index.md
  - Environments:
      - ImpulsiveWalk-v0: envs/impulsive_walk.md
      - AssistWalk-v0: envs/assist_walk.md
      - ExoWalk3D-v0: envs/exo_walk_3d.md
      - BrakeWalk-v0: envs/brake_walk.md
  - Engines, admissibility, experts: engines.md
  - Results and reproductions: results.md
  - Your reproduction: reproduced.md
  - Training: training.md
  - Speed: performance.md
  - Studies at scale: studies.md
  - API reference: reference/api.md

extra_css:
  - stylesheets/extra.css
