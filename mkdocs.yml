site_name: exoarm
site_description: Simulate, tune and compare controllers of an upper-limb exoskeleton and its wearer
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: mkdocs
nav:
  - Home: index.md
  - The model file: model-file.md
  - Reproduction: reproduction.md
  - Notes on the paper: paper-notes.md
  - Architecture: architecture.md
  - Performance: performance.md
  - Batches on a cluster: cluster.md
  - Changelog: changelog.md
validation:
  links:
    not_found: warn
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn
