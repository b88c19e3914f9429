site_name: ndo_pin
site_description: Nonlinear disturbance observers for robot manipulators, built on Pinocchio
docs_dir: docs
site_dir: site
strict: true
hooks:
  - tools/mkdocs_hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  palette:
    - scheme: default
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2
            inherited_members: true
nav:
  - Home: index.md
  - The observer:
      - The observer: observer.md
      - The mathematics: math.md
      - The observers compared: comparison.md
      - More observers: observers.md
  - Simulation: simulation.md
  - Logs: logs.md
  - Current-driven arms: current.md
  - Identification, payload and contacts: identification.md
  - Where it was touched: contact.md
  - Live robot: live.md
  - Gain design and the certificate:
      - Certificate and gain design: certificate.md
      - Derivations: gain.md
  - Robustness studies: studies.md
  - Reliability: reliability.md
  - Tested versions: versions.md
  - Benchmarks: benchmarks.md
  - Development: development.md
  - API reference:
      - ndo_pin: api/index.md
      - ndo_pin.contact: api/contact.md
      - ndo_pin.live: api/live.md
      - ndo_pin.sim: api/sim.md
      - ndo_pin.viz: api/viz.md
      - ndo_pin.study: api/study.md
