"""rl687.report.pages.explorer: the settings it holds, its data, and the built page in a browser.

The browser tests (marked ``site``) open the built site from ``file://`` in the system
chromium through playwright, as the site's other browser checks do, pick settings and
read back what the page plots, and compare it with the same runs read from the results
cache through `rl687.report.figures.curve_series`, which the static figures draw.
"""

from __future__ import annotations

import re
from urllib.parse import urlsplit

import numpy as np
import pandas as pd
import pytest

from rl687.errors import ConfigError
from rl687.report.pages import explorer
from rl687.report.pdf import CHROMIUM, CHROMIUM_ARGS

# -- the settings and the data ----------------------------------------------------------------


def test_the_swept_parameters_of_each_algorithm():
    assert explorer.swept_fields("sarsa") == ("alpha", "n", "order")
    assert explorer.swept_fields("actor-critic") == ("alpha_w", "alpha_theta", "order")
    assert explorer.swept_fields("sarsa-lambda") == ("lam",)


def test_the_settings_are_the_base_and_every_sweep_value_each_once():
    chosen = explorer.explorer_settings()
    here = [c for a, c in chosen if a == "sarsa" and c.env_id == "CartPole-v1"]
    # the base (α 0.001, n 8, order 2), four more α, three more n, three more orders
    assert len(here) == 11 == len(set(here))
    assert (here[0].alpha, here[0].n, here[0].order) == (0.001, 8, 2)
    assert {c.alpha for c in here} == {0.0001, 0.001, 0.01, 0.1, 1.0}
    assert {c.n for c in here} == {1, 2, 4, 8}
    lams = [c.lam for a, c in chosen if a == "sarsa-lambda" and c.env_id == "Acrobot-v1"]
    assert lams == [0.9, 0.0, 0.5, 0.8, 0.95, 1.0]  # the setting's λ first, as a base
    assert all(c.runs == 5 for _, c in chosen)


def test_the_settings_the_audit_judges_get_its_runs():
    chosen = explorer.with_more_runs(explorer.explorer_settings(), 30)
    runs = {c.runs for _, c in chosen}
    assert runs == {5, 30}
    base = next(c for a, c in chosen if a == "sarsa" and c.env_id == "CartPole-v1")
    assert base.runs == 30  # the audit judges the base setting's claims


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("smooth", 0, "smooth must be an integer >= 1 and <= 9223372036854775807; got 0"),
        ("runs", 0, "runs must be None or an integer >= 1 and <= 9223372036854775807; got 0"),
        ("runs", 2.5, "runs must be None or an integer >= 1 and <= 9223372036854775807; got 2.5"),
        ("seed", -1, "seed must be an integer >= 0 and <= 9223372036854775807; got -1"),
        (
            "seed",
            2**64,
            "seed must be an integer >= 0 and <= 9223372036854775807; got 18446744073709551616",
        ),
        (
            "more_runs",
            1,
            "more_runs must be None or an integer >= runs and <= 9223372036854775807; got 1",
        ),
        (
            "more_runs",
            True,
            "more_runs must be None or an integer >= runs and <= 9223372036854775807; got True",
        ),
    ],
)
def test_a_bad_parameter_is_named(name, value, message):
    params = {"runs": None, "seed": 0, "smooth": 10, "more_runs": 30, name: value}
    with pytest.raises(ConfigError, match=re.escape(message)):
        explorer.ExplorerPage(params, engine={"cache": True, "workers": 1})


def test_a_run_keeps_its_returns_until_it_diverged():
    from rl687.learning.episodes import Episodes

    runs = [
        Episodes(np.array([1.0, 2.0, 3.0]), np.array([5, 5, 5]), np.zeros(3, bool)),
        Episodes(
            np.array([4.5, np.nan, np.nan]), np.array([5, 0, 0]), np.array([False, True, True])
        ),
    ]
    returns, diverged = explorer._runs_of(runs)
    assert returns == [[1, 2, 3], [4.5]]
    assert isinstance(returns[0][0], int)  # whole returns are written without a fraction
    assert diverged == [None, 2]  # 1-based, as the figures mark it


def test_the_page_holds_its_data_compressed_and_the_same_every_time():
    from rl687.report.interactive import unpacked

    data = {"settings": [{"name": "α = 0.1", "returns": [[1, 2, 3]]}], "t": [None, 12.7]}
    a, b = explorer.explorer_html(data, 10), explorer.explorer_html(data, 10)
    assert a == b
    packed = re.search(r'id="rl687-explorer-data">([^<]+)</script>', a).group(1)
    assert unpacked(packed) == data
    assert 'data-smooth="10"' in a


# -- the built page in a browser ----------------------------------------------------------


@pytest.fixture(scope="module")
def browser():
    if not CHROMIUM.is_file():
        pytest.fail(f"{CHROMIUM} is missing: `make browser` installs it", pytrace=False)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=list(CHROMIUM_ARGS))
        yield b
        b.close()


def _open(browser, built_site, page_name: str, ready: str):
    """Open a built page from file://; fail on a script error or a request off the machine."""
    context = browser.new_context(viewport={"width": 1280, "height": 1000})
    page = context.new_page()
    problems: list[str] = []
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on(
        "request",
        lambda r: (
            problems.append(f"request: {r.url}")
            if urlsplit(r.url).scheme not in ("file", "data", "blob", "about")
            else None
        ),
    )
    page.goto(built_site.html_file(page_name).as_uri(), wait_until="load")
    page.wait_for_selector(ready, timeout=20_000)
    page.problems = problems
    return page


@pytest.fixture
def explorer_page(browser, built_site):
    page = _open(browser, built_site, "book/_generated/explorer", "#rl687-explorer[data-ready]")
    yield page
    assert not page.problems, page.problems
    page.context.close()


def _plotted(page) -> list[dict]:
    return page.evaluate(
        """() => document.getElementById('rl687-explorer').rl687.series.map(s => ({
            name: s.name, runs: s.runs, first: s.first,
            mean: s.mean, low: s.low, high: s.high}))"""
    )


def _cached_series(algo: str, env_id: str, values: dict, smooth: int):
    """The series the static figure draws of a setting, from the results cache."""
    from rl687.report.figures import curve_series
    from rl687.running.compute import compute
    from rl687.running.experiment import to_frame

    chosen = explorer.with_more_runs(explorer.explorer_settings(), 30)
    (config,) = [
        c
        for a, c in chosen
        if a == algo and c.env_id == env_id and all(getattr(c, k) == v for k, v in values.items())
    ]
    (runs,) = compute([config], workers=1)
    (series,) = curve_series("reward", to_frame(config, runs), smooth=smooth)
    return config, series


def _same(plotted: dict, series) -> None:
    np.testing.assert_allclose(plotted["mean"], series.mean, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(plotted["low"], series.low, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(plotted["high"], series.high, rtol=1e-9, atol=1e-9)
    assert plotted["first"] == series.first


@pytest.mark.site
def test_picking_a_setting_plots_its_numbers_from_the_cache(explorer_page):
    page = explorer_page
    page.select_option("#rl687-env", "CartPole-v1")
    page.select_option("#rl687-algo", "sarsa")
    (base,) = _plotted(page)
    assert base["name"] == "α = 0.001, n = 8, order = 2"
    page.select_option("#rl687-param-alpha", "0.01")
    (picked,) = _plotted(page)
    assert picked["name"] == "α = 0.01, n = 8, order = 2"
    config, series = _cached_series("sarsa", "CartPole-v1", {"alpha": 0.01, "n": 8, "order": 2}, 10)
    assert picked["runs"] == config.runs
    _same(picked, series)
    assert not np.allclose(base["mean"][:100], picked["mean"][:100])
    # another window: the figure's numbers follow
    page.select_option("#rl687-smooth", "1")
    (raw,) = _plotted(page)
    _same(raw, _cached_series("sarsa", "CartPole-v1", {"alpha": 0.01, "n": 8, "order": 2}, 1)[1])
    assert (
        page.locator("#rl687-explorer-chart .rl687-legend")
        .inner_text()
        .startswith(f"mean of {config.runs} runs")
    )


@pytest.mark.site
def test_a_diverged_setting_stops_where_its_first_run_diverged(explorer_page):
    page = explorer_page
    page.select_option("#rl687-env", "CartPole-v1")
    page.select_option("#rl687-algo", "actor-critic")
    page.select_option("#rl687-param-alpha_w", "8")
    (plotted,) = _plotted(page)
    _, series = _cached_series("actor-critic", "CartPole-v1", {"alpha_w": 8.0}, 10)
    _same(plotted, series)
    if series.first is not None:  # the mark the static figure draws
        assert page.locator("#rl687-explorer-chart .rl687-diverged").count() == 1
        assert "diverged" in page.locator("#rl687-explorer-chart .rl687-legend").inner_text()


@pytest.mark.site
def test_two_settings_share_the_axes_and_one_is_removed(explorer_page):
    page = explorer_page
    page.select_option("#rl687-env", "Acrobot-v1")
    page.select_option("#rl687-algo", "sarsa")
    page.click("#rl687-keep")
    page.select_option("#rl687-param-n", "1")
    names = [s["name"] for s in _plotted(page)]
    assert names == ["α = 0.001, n = 8, order = 1", "α = 0.001, n = 1, order = 1"]
    assert page.locator("#rl687-explorer-chart path.rl687-line").count() == 2
    page.screenshot(path=_shot(page, "explorer-two-settings"), full_page=False)
    page.click(".rl687-kept .rl687-remove")
    assert [s["name"] for s in _plotted(page)] == ["α = 0.001, n = 1, order = 1"]


def _shot(page, name: str) -> str:
    from conftest import ROOT

    folder = ROOT / "_build" / "screenshots"
    folder.mkdir(parents=True, exist_ok=True)
    return str(folder / f"{name}.png")


def _episode_of(text: str, near: int) -> int:
    """The episode a readout names; the pointer lands within a pixel of the one aimed at."""
    e = int(re.search(r"episode (\d+):", text).group(1))
    assert abs(e - near) <= 2, text
    return e


def _hover_point(page, root: str, series: int, index: int) -> None:
    """Move the mouse onto point ``index`` of curve ``series`` of the chart in ``root``."""
    page.locator(f"{root} svg").scroll_into_view_if_needed()
    x, y = page.evaluate(
        """([root, k, i]) => {
            const chart = document.querySelector(root).rl687 ||
                          document.querySelector(root + ' .rl687-chart').rl687;
            const p = chart.point(chart.spec.series[k], i);
            const box = chart.svg.getBoundingClientRect();
            return [box.left + chart.px(p[0]) / 640 * box.width,
                    box.top + chart.py(p[1]) / 360 * box.height];
        }""",
        [root, series, index],
    )
    page.mouse.move(x, y)


@pytest.mark.site
def test_hovering_a_curve_reads_out_its_setting_mean_and_interval(explorer_page):
    page = explorer_page
    page.select_option("#rl687-env", "CartPole-v1")
    page.select_option("#rl687-algo", "sarsa")
    page.select_option("#rl687-param-n", "4")
    _, series = _cached_series("sarsa", "CartPole-v1", {"alpha": 0.001, "n": 4, "order": 2}, 10)
    _hover_point(page, "#rl687-explorer-chart", 0, 199)
    text = page.locator("#rl687-explorer-chart .rl687-readout").inner_text()
    e = _episode_of(text, near=200)
    i = e - 1
    expected = (
        f"α = 0.001, n = 4, order = 2, episode {e}: mean {series.mean[i]:.2f}, "
        f"95% interval [{series.low[i]:.2f}, {series.high[i]:.2f}], {series.runs} runs"
    )
    assert text == expected
    assert page.locator("#rl687-explorer-chart .rl687-tip").inner_text() == expected
    page.screenshot(path=_shot(page, "explorer-hover"), full_page=False)
    # another setting: the readout of the one before is gone
    page.select_option("#rl687-param-n", "2")
    assert page.locator("#rl687-explorer-chart .rl687-tip").is_hidden()
    assert page.locator("#rl687-explorer-chart .rl687-readout").inner_text().startswith("Hover")


@pytest.mark.site
def test_the_controls_are_reached_by_tab_and_the_figure_by_the_arrow_keys(explorer_page):
    page = explorer_page
    page.focus("#rl687-env")
    reached = []
    for _ in range(12):
        reached.append(
            page.evaluate("(document.activeElement.id || document.activeElement.tagName)")
        )
        page.keyboard.press("Tab")
    wanted = ["rl687-env", "rl687-algo", "rl687-param-alpha", "rl687-param-n"]
    wanted += ["rl687-param-order", "rl687-smooth", "rl687-keep"]
    assert reached[: len(wanted)] == wanted
    assert "BUTTON" in reached and "svg" in [r.lower() for r in reached]  # legend, figure
    page.focus("#rl687-explorer-chart svg")
    page.keyboard.press("ArrowRight")
    page.keyboard.press("ArrowRight")
    text = page.locator("#rl687-explorer-chart .rl687-readout").inner_text()
    assert text.startswith("α = 0.001, n = 8, order = 2, episode 3: mean ")
    # the keyboard picks a setting too
    page.focus("#rl687-param-alpha")
    page.keyboard.press("ArrowDown")
    (plotted,) = _plotted(page)
    assert plotted["name"] == "α = 0.01, n = 8, order = 2"


@pytest.mark.site
def test_the_plotted_data_downloads_as_csv(explorer_page):
    page = explorer_page
    with page.expect_download() as download:
        page.click("#rl687-explorer .rl687-csv")
    text = open(download.value.path(), encoding="utf-8").read()
    lines = text.splitlines()
    assert lines[0] == "setting,episode,mean,lower,upper,runs"
    (plotted,) = _plotted(page)
    assert len(lines) == 1 + len(plotted["mean"])
    first = lines[1].rsplit(",", 5)
    assert first[0] == f'"{plotted["name"]}"' and first[1] == "1"
    assert float(first[2]) == pytest.approx(plotted["mean"][0])


# -- the interactive figures of an algorithm page -----------------------------------------------


@pytest.fixture
def sarsa_page(browser, built_site):
    page = _open(browser, built_site, "book/_generated/sarsa_cartpole", ".rl687-live .rl687-plot")
    yield page
    assert not page.problems, page.problems
    page.context.close()


@pytest.mark.site
def test_each_curve_figure_has_its_interactive_version_and_its_csv(sarsa_page, built_site):
    page = sarsa_page
    figures = page.evaluate(
        """() => Array.from(document.querySelectorAll('figure')).map(f => ({
            id: f.id, live: !!f.querySelector('.rl687-live svg'),
            csv: (f.querySelector('figcaption a[href$=".csv"]') || {}).href || null}))"""
    )
    curves = [f for f in figures if re.search(r"-(reward|learning|cumulative)$", f["id"])]
    assert {f["id"] for f in curves} >= {
        "fig-sarsa-cartpole-alpha-reward",
        "fig-sarsa-cartpole-n-reward",
        "fig-sarsa-cartpole-order-reward",
    }
    for f in curves:
        assert f["live"], f["id"]
        assert f["csv"], f["id"]
        path = built_site.html / urlsplit(f["csv"]).path.split("/_build/html/")[-1]
        rows = pd.read_csv(path)
        assert tuple(rows.columns) == ("setting", "episode", "mean", "lower", "upper", "runs")
        assert len(rows) > 0
    # the numbers of the α figure are the CSV's
    spec = page.evaluate(
        "() => document.querySelector('#fig-sarsa-cartpole-alpha-reward .rl687-chart').rl687.spec"
    )
    link = next(f["csv"] for f in curves if f["id"] == "fig-sarsa-cartpole-alpha-reward")
    rows = pd.read_csv(built_site.html / urlsplit(link).path.split("/_build/html/")[-1])
    for s in spec["series"]:
        mine = rows[rows["setting"] == s["name"]]
        assert len(mine) == len(s["mean"])
        np.testing.assert_allclose(mine["mean"], s["mean"], rtol=1e-6)


@pytest.mark.site
def test_hover_and_legend_of_a_sweep_figure(sarsa_page):
    page = sarsa_page
    root = "#fig-sarsa-cartpole-alpha-reward"
    spec = page.evaluate(f"() => document.querySelector('{root} .rl687-chart').rl687.spec")
    s = spec["series"][1]
    _hover_point(page, root, 1, 49)
    text = page.locator(f"{root} .rl687-readout").inner_text()
    i = _episode_of(text, near=50) - 1
    assert text == (
        f"{s['name']}, episode {i + 1}: mean {s['mean'][i]:.2f}, 95% interval "
        f"[{s['low'][i]:.2f}, {s['high'][i]:.2f}], {s['runs']} runs"
    )
    page.screenshot(path=_shot(page, "sarsa-cartpole-alpha-hover"), full_page=False)
    lines = page.locator(f"{root} path.rl687-line")
    before = lines.count()
    key = page.locator(f"{root} .rl687-key").nth(1)
    key.click()
    assert key.get_attribute("aria-pressed") == "false"
    assert lines.count() == before - 1
    key.click()
    assert lines.count() == before


@pytest.mark.site
def test_printed_the_page_shows_the_png_figures(sarsa_page):
    page = sarsa_page
    page.emulate_media(media="print")
    shown = page.evaluate(
        """() => {
            const f = document.querySelector('#fig-sarsa-cartpole-alpha-reward');
            return [getComputedStyle(f.querySelector('img')).display,
                    getComputedStyle(f.querySelector('.rl687-live')).display];
        }"""
    )
    assert shown == ["block", "none"]
    page.emulate_media(media="screen")
    shown = page.evaluate(
        "() => getComputedStyle(document.querySelector("
        "'#fig-sarsa-cartpole-alpha-reward img')).display"
    )
    assert shown == "none"
