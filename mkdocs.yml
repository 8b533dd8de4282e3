# Documentation site: `mkdocs build --strict` (tests/test_docs.py builds it in CI).
# Works offline, at build and view time: KaTeX is bundled in docs/assets/katex, the
# theme uses system fonts, and docs/hooks.py refuses a page that loads anything remote.
site_name: granular
site_description: The discrete element method for granular flow, readable and fast.
docs_dir: docs
use_directory_urls: false          # plain .html links: the site also works from file://
exclude_docs: |
  hooks.py
  __pycache__/
watch:
  - granular
  - lessons

theme:
  name: material
  font: false                      # no web fonts (they would come from the network)
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  palette:
    primary: brown
    accent: amber

hooks:
  - docs/hooks.py

extra_css:
  - assets/katex/katex.min.css
  - assets/extra.css
extra_javascript:
  - assets/katex/katex.min.js
  - assets/katex/contrib/auto-render.min.js
  - assets/katex-init.js

markdown_extensions:
  - admonition
  - attr_list
  - footnotes
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

plugins:
  - search
  - mkdocs-jupyter:
      include: ["lessons/*.ipynb"]
      execute: true
      allow_errors: false          # a lesson that raises fails the build
      kernel_name: python3
      ignore_h1_titles: true
      include_source: true         # the .ipynb is downloadable beside its page
      cache: false                 # always run the lessons against the current engine
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            extensions:
              - docs/hooks.py:SphinxRoles
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts:
      - The explicit cycle: concepts/cycle.md
      - The engine's layout: concepts/engine.md
      - The linear contact model: concepts/contact-model.md
      - The Hertz–Mindlin law: concepts/hertz.md
      - 2D and 3D: concepts/dimensions.md
      - Units: concepts/units.md
      - The timestep: concepts/timestep.md
      - Damping: concepts/damping.md
      - The energy ledger: concepts/energy.md
      - Clumps: concepts/clumps.md
      - Clusters and bonds: concepts/clusters.md
  - Lessons:                      # docs/hooks.py adds every lessons/*.ipynb here
      - Overview: lessons/index.md
  - API reference:
      - Overview: api/index.md
      - Simulation: api/simulation.md
      - Scene and walls: api/scene.md
      - Clumps and clusters: api/clumps.md
      - Contact model: api/contact.md
      - Timestep: api/timestep.md
      - Measurements: api/measure.md
      - Scenes: api/scenes.md
      - Geometry: api/geometry.md
      - Neighbours: api/neighbors.md
      - Motion: api/motion.md
      - Errors: api/errors.md
      - Tools:
          - The jobs: api/tools.md
          - Parameter sweeps: api/sweep.md
          - LIGGGHTS decks and dumps: api/liggghts.md
          - Benchmarks: api/bench.md
      - Figures: api/viz.md
  - Running a scene in LIGGGHTS: liggghts.md
  - "Looking at 3D: ParaView, notebooks": paraview.md
  - "Long runs: restart and checkpoints": long-runs.md
  - Results: results.md
  - "Verification: Chung & Ooi": verification.md
  - Performance: performance.md
  - How to cite: cite.md
