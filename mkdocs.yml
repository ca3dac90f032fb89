# The manual: `make docs` builds it with --strict into out/site (a broken link, a missing page
# or an unlisted page is an error); `make test` runs that build.
site_name: pcrc
site_description: Robot confidence and role change for physical human-robot collaboration (ROS 2 Jazzy)
docs_dir: docs
site_dir: out/site
strict: true
use_directory_urls: false  # the built site opens from file:// without a web server

theme:
  name: material
  font: false  # no fonts fetched from the network: the site reads offline
  features:
    - navigation.sections
    - navigation.top
    - navigation.footer
    - toc.follow
    - content.code.copy
    - search.highlight
  palette:
    primary: indigo

extra_css:
  - stylesheets/extra.css

hooks:
  - docs/_hooks/shared_images.py  # the Foxglove renders under config/foxglove/, not copied

exclude_docs: |
  _hooks/

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
  nav:
    not_found: warn  # a page in the nav that does not exist fails the strict build

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight:
      use_pygments: true
  - pymdownx.inlinehilite

nav:
  - Home: index.md
  - Guides:
      - Install: guides/install.md
      - The demo: guides/demo.md
      - Beside a real UR-10: guides/ur10.md
      - Closed loop and the command mux: guides/closed-loop.md
      - The exoskeleton cell: guides/exoskeleton.md
      - Your own grip data: guides/grip-data.md
      - Replay in CI: guides/replay-ci.md
      - Foxglove: guides/foxglove.md
      - Writing your own case study: guides/case-study.md
      - Composing cells: guides/composing.md
      - Configuration files: guides/configuration.md
      - Authority integrity: guides/authority-integrity.md
      - Damaged files: guides/damaged-files.md
      - Fitting a case study: guides/fit.md
      - Shared control: guides/shared-control.md
  - Concepts:
      - The model (specification): concepts/model.md
      - Time, ticks and replay: concepts/time.md
      - Replay: concepts/replay.md
      - The wire contract: concepts/wire-contract.md
      - Safety: concepts/safety.md
      - Bad input and limits: concepts/bad-input.md
      - Grip perception: concepts/grip.md
  - Reference:
      - Topics: reference/topics.md
      - Node parameters: reference/parameters.md
      - Command line: reference/cli.md
      - Configuration schemas: reference/config.md
      - Where things live: reference/layout.md
  - Benchmarks:
      - Results: benchmarks.md
      - What the figures mean: benchmarks-notes.md
