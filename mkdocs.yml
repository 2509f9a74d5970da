# The reference pages in docs/, built with MkDocs in strict mode: a broken link, a missing anchor or a
# page left out of nav is an error (tests/test_docs_build.py runs `mkdocs build --strict`).
site_name: AUV autopilot and headless simulator
docs_dir: docs
site_dir: site
strict: true
theme:
  name: mkdocs
use_directory_urls: false
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
nav:
  - Home: index.md
  - Running a mission: running.md
  - Architecture: architecture.md
  - Adding a swappable part: swappable-parts.md
  - Lockstep and determinism: lockstep.md
  - Wire conventions: wire.md
  - Estimator: estimator.md
  - Control laws: control-laws.md
  - Guidance: guidance.md
  - Actuation: actuation.md
  - Vehicles and scenarios: vehicles-scenarios.md
  - Fleets: fleets.md
  - Campaigns and comparisons: campaigns.md
  - Reports and Foxglove: reports.md
  - Foxglove live: foxglove.md
  - Tools: tools.md
  - Seeds through the graph: reproduce.md
  - Performance: performance.md
  - File formats: file-formats.md
  - Parameters: parameters.md
  - References: references.md
