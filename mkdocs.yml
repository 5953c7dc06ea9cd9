# The documentation site: `mkdocs serve`, or `mkdocs build --strict` (the docs extra; .ci/run builds it).
# tools/docsite.py's hooks check the pages' generated blocks against the reports, bring the committed reports
# and their figures into the site, and write the command-line and Python API references.
site_name: rsm-tune
site_description: Tune path planners by response surface methodology.
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - toc.follow
    - search.highlight
    - content.code.copy
hooks:
  - tools/docsite.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src, .]
          options:
            extensions: [tools/docsite.py:SphinxRoles]
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 3
            members_order: source
            show_signature_annotations: true
            separate_signature: true
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite
# a broken link, a missing page or anchor, and a page of docs/ left out of the nav are warnings, so
# errors under --strict; the committed reports (tools/docsite.py adds them) are linked, not listed
validation:
  omitted_files: warn
  not_found: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
not_in_nav: |
  /reports/
  /worlds/
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Walkthroughs:
      - The paper's campaign: walkthrough.md
      - A suite of flights: suite.md
      - RSM against other tuners: tuners.md
      - Sequential RSM: sequential.md
      - OMPL's planners: ompl.md
      - Your own building: own-building.md
  - Your own work:
      - A campaign for your own function: own-function.md
      - Designs, factors and optimisation: designs.md
      - Exporting tuned gains: export.md
  - Reference:
      - Command line: cli.md
      - Python API: api.md
      - File formats: file-formats.md
      - Re-running: rerunning.md
      - Bad input and faults: faults.md
      - Running on a Dask cluster: dask.md
      - How the planners work: planners.md
      - How the statistics are defined: statistics.md
  - The project:
      - Benchmarks: benchmarks.md
      - The test suite: tests.md
      - Layout: layout.md
      - Design notes: design.md
