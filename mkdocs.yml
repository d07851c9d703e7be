site_name: paltorch
site_description: Heterogeneous Robocode teams with personality-adjusted learning (PAL), in PyTorch / TorchRL
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - User guide: guide.md
  - Neural learners: neural.md
  - Agent models: agent-models.md
  - Search and crossplay: search.md
  - Real Robocode: robocode.md
  - Python API: api.md
  - Extending: extending.md
  - Architecture: architecture.md
  - Fidelity: fidelity.md
  - Performance: performance.md
  - Reproduction: reproduction.md
  - Development: development.md
  - Glossary: glossary.md
  - Reference:
      - paltorch.arena: reference/arena.md
      - paltorch.envs: reference/envs.md
      - paltorch.pal: reference/pal.md
      - paltorch.training: reference/training.md
      - paltorch.report: reference/report.md
      - paltorch.tune: reference/tune.md
      - paltorch.robocode: reference/robocode.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            members_order: source
markdown_extensions:
  - tables
  - admonition
  - pymdownx.superfences
  - toc:
      permalink: true
validation:
  links:
    not_found: warn
    absolute_links: warn
    unrecognized_links: warn
