site_name: obs-mujoco
site_description: The observer-based controllers of "New Trends in Observer-Based Control, Vol. 2" against real physics
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
exclude_docs: |
  hooks.py
  results/
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            docstring_style: null
            heading_level: 2
markdown_extensions:
  - tables
  - attr_list
  - admonition
  - toc:
      permalink: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Chapters:
      - chapters/index.md
      - demo: chapters/demo.md
      - "1 power system": chapters/ch01.md
      - "2 wind turbine": chapters/ch02.md
      - "3 DG graphical games": chapters/ch03.md
      - "4 anaerobic digestion": chapters/ch04.md
      - "5 mobile robot": chapters/ch05.md
      - "6 flexible arm": chapters/ch06.md
      - "7 three-DOF arm": chapters/ch07.md
      - "8 spacecraft attitude": chapters/ch08.md
      - "9 Mars rendezvous FDI": chapters/ch09.md
      - "10 vehicle lateral UIO": chapters/ch10.md
  - Challenges: challenges.md
  - Campaigns: campaigns.md
  - Robustness atlas: atlas.md
  - How-to:
      - Your own controller: howto/own-controller.md
      - A new chapter: howto/new-chapter.md
      - A new challenge: howto/new-challenge.md
      - A campaign on a cluster: howto/cluster.md
  - Reference:
      - Python API: reference/api.md
      - Command line: reference/cli.md
