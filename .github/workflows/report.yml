# Checks the report on every push and pull request, and publishes the built site
# (with its PDF) to GitHub Pages from the default branch.
#
# The test step is the README's `make test`, the same command as .ci/run
# (tests/test_workflow.py checks that the three agree).
name: report

on:
  push:
  pull_request:

# Nothing by default; each job asks for what it needs.
permissions: {}

concurrency:
  group: report-${{ github.ref }}
  cancel-in-progress: true

jobs:
  test:
    name: Lint, tests, notebooks and site
    runs-on: ubuntu-24.04
    timeout-minutes: 120
    permissions:
      contents: read
    steps:
      - uses: actions/checkout@11bd71901bbe5b1630ceea73d27597364c9af683 # v4.2.2
        with:
          persist-credentials: false

      - uses: actions/setup-python@a26af69be951a213d495a4c3e4e4022e16d87065 # v5.6.0
        with:
          python-version: "3.11"
          cache: pip
          cache-dependency-path: requirements.txt

      # Finished runs (.rl687-cache) and the engine's compiled loops
      # (rl687/__pycache__/numba-<hash of the package source>). The key hashes every
      # file that can change a result: the package's source and the pinned
      # requirements (numpy, numba, gymnasium ...). Any change to either starts from
      # an empty cache, so a changed kernel never reads results of the old one.
      - name: Restore the results cache and the compiled code
        uses: actions/cache@5a3ec84eff668545956fd18022155c47e93e2684 # v4.2.3
        with:
          path: |
            .rl687-cache
            rl687/__pycache__/numba-*
          key: rl687-results-${{ runner.os }}-py3.11-${{ hashFiles('rl687/**/*.py', 'requirements.txt') }}

      # The site tests drive the system chromium (/usr/bin/chromium) through
      # playwright; `make browser` installs it with apt where it is missing.
      - name: Chromium for the site tests
        run: sudo make browser

      - name: Test
        run: make test

      # The site the tests checked, with the PDF linked from its first page.
      - name: Print the report to a PDF
        if: github.event_name == 'push' && github.ref_name == github.event.repository.default_branch
        run: make pdf

      - name: Upload the site
        if: github.event_name == 'push' && github.ref_name == github.event.repository.default_branch
        uses: actions/upload-pages-artifact@56afc609e74202658d3ffba0e8f6dda462b719fa # v3.0.1
        with:
          path: _build/html

  pages:
    name: Publish the site
    needs: test
    if: github.event_name == 'push' && github.ref_name == github.event.repository.default_branch
    runs-on: ubuntu-24.04
    timeout-minutes: 10
    permissions:
      pages: write # to deploy to GitHub Pages
      id-token: write # to prove to Pages that the deployment comes from this workflow
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@d6db90164ac5ed86f2b6aed7e0febac5b3c0c03e # v4.0.5
