"""`servotwin app` as a user meets it: the command serves the page, Chromium (the
operating system's, driven by Playwright) loads it, and the tests type, slide, upload
and download as a person would. Run them alone with `pytest -m browser`; without a
Chromium they skip, saying how to get one.

The latency from a slider step to the redrawn plot is measured in the page (keydown to
the second animation frame after the plot's data arrived) and printed, not asserted;
benchmarks/app_latency.py measures it over many steps.
"""

import math
import os

import pytest

from servotwin import EHSA
from servotwin.app import browser as browser_tools
from servotwin.app.fields import text_of
from servotwin.cli.commands import main

pytestmark = pytest.mark.browser

WAIT = 60_000  # [ms] for the page on a busy 2-core machine


def chromium_or_skip():
    pytest.importorskip("playwright.sync_api", reason="playwright is not installed: "
                        "pip install '.[test]'")
    if browser_tools.chromium() is None:
        pytest.skip(f"no Chromium at {browser_tools.CHROMIUM}: install the operating "
                    "system's (apt-get install chromium) or set SERVOTWIN_CHROMIUM to one")
    return browser_tools.chromium()


@pytest.fixture(scope="module")
def browser():
    path = chromium_or_skip()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=path, args=list(browser_tools.ARGS))
        yield b
        b.close()


@pytest.fixture(scope="module")
def server(browser, tmp_path_factory):
    """`servotwin app --port N` in a process of its own, as a user starts it."""
    log = tmp_path_factory.mktemp("app") / "server.log"
    try:
        with browser_tools.served(log=log) as url:
            yield url
    except RuntimeError as exc:
        pytest.fail(f"{exc}: {log.read_text()}")


@pytest.fixture()
def page(browser, server):
    context = browser.new_context(accept_downloads=True, viewport={"width": 1500, "height": 1200})
    p = context.new_page()
    p.set_default_timeout(WAIT)
    p.goto(server, timeout=WAIT)
    p.locator("[data-coef='Krel']").wait_for()
    yield p
    context.close()


def coef(page, name):
    return page.locator(f"[data-coef='{name}']").inner_text()


def field(page, name):
    return page.locator(f".st-field-{name} input")


def type_into(page, name, text):
    box = field(page, name)
    box.fill(text)
    box.press("Enter")


def wait_text(page, name, text):
    from playwright.sync_api import expect

    expect(page.locator(f"[data-coef='{name}']")).to_have_text(text, timeout=WAIT)


def cli_error(capsys, argv):
    assert main(argv) == 2
    return capsys.readouterr().err.strip().removeprefix("servotwin: error: ")


# ------------------------------------------------------------------------------------
def test_the_page_loads_with_the_papers_servo(page):
    assert page.title() == "servotwin"
    assert coef(page, "Krel") == "5e+07 N/m"  # GAP·(GM/KSF)·GP·AJ = 10·5e-5·5e10·2e-3
    assert coef(page, "ζ") == "1.6"
    assert coef(page, "Cass") == "320050 N·s/m"
    assert field(page, "GAP").input_value() == "1e4"
    assert field(page, "command").input_value() == "step:0.9mm"
    for name in ("lag", "lag_x_crossover", "Kass_over_Krel", "linear_step", "rate_limit"):
        assert page.locator(f"[data-check='{name}']").count() == 1
    assert page.locator("canvas").count() >= 1


def test_moving_gap_updates_krel_zeta_and_the_plot(page, capsys):
    page.wait_for_function("() => window.Bokeh && Bokeh.documents.length > 0")
    page.evaluate(browser_tools.PROBE)
    before = page.evaluate(browser_tools.POSITION)
    latency = browser_tools.slider_step(page)
    gap_text = field(page, "GAP").input_value()
    assert gap_text == "1.12e4"  # one step of 10**(1/20) up from 1e4 mA/m
    p = EHSA.default()
    krel = float(gap_text) * 1e-3 * p.GM / p.KSF * p.GP * p.AJ  # eq. 6
    cass = p.CJ + p.GP / p.GQ * p.AJ**2  # eq. 8
    wait_text(page, "Krel", f"{krel:.6g} N/m")
    assert coef(page, "ζ") == f"{cass / (2 * math.sqrt(p.MJ * krel)):.4g}"
    after = page.evaluate(browser_tools.POSITION)
    assert after["t"] == before["t"]
    # a stiffer loop rises sooner: at 5 ms the surface is further along
    k = min(range(len(after["t"])), key=lambda i: abs(after["t"][i] - 5.0))
    assert after["xj"][k] > before["xj"][k] * 1.05
    with capsys.disabled():
        print(f"\n[app latency] slider step -> redrawn plot: {latency:.0f} ms (target < 200 ms;"
              f" load average {os.getloadavg()[0]:.1f}; benchmarks/app_latency.py for more)")


def test_loading_a_datasheet_fills_the_fields(page):
    from servotwin.params.datasheet import example

    path = str(example("ehsa"))
    want = EHSA.from_datasheet(path)
    page.locator(".st-upload-datasheet input[type=file]").set_input_files(path)
    from playwright.sync_api import expect

    expect(field(page, "GP")).to_have_value(text_of(want, "GP"), timeout=WAIT)
    for name in ("GAP", "AJ", "MJ", "XJM", "WSV", "PSR", "GQ", "VJ"):
        assert field(page, name).input_value() == text_of(want, name), name
    for name in ("valve_order", "compressible"):
        assert page.locator(f".st-field-{name} select").input_value() == text_of(want, name)
    wait_text(page, "M", f"{want.MJ:.6g} kg")


def test_a_downloaded_parameter_file_is_accepted_by_compare(page, tmp_path, capsys):
    type_into(page, "GAP", "2e4")
    wait_text(page, "Krel", "1e+08 N/m")
    with page.expect_download() as info:
        page.locator(".st-download-params button").click()
    path = tmp_path / info.value.suggested_filename
    info.value.save_as(path)
    assert path.name == "ehsa.toml"
    assert main(["compare", "ehsa", "--params", str(path), "--json"]) == 0
    out = capsys.readouterr().out
    assert '"Krel": 100000000.0' in out and '"limits_reached": []' in out


def test_an_out_of_range_value_shows_the_command_lines_message(page, capsys):
    type_into(page, "GAP", "-5")
    error = page.locator(".st-error-GAP div.st-error")
    error.wait_for()
    assert error.inner_text() == cli_error(capsys, ["compare", "ehsa", "--set", "GAP=-5 mA/m"])
    assert coef(page, "Krel") == "5e+07 N/m"  # the last accepted set stays
    type_into(page, "command", "stp:1mm")
    error = page.locator(".st-error-command div.st-error")
    error.wait_for()
    # the field's name where the command line names its flag
    assert "--" + error.inner_text() == cli_error(capsys, ["compare", "ehsa", "--command",
                                                           "stp:1mm"])


def test_an_ema_at_its_current_limit_says_so(page):
    page.get_by_role("button", name="EMA").click()
    field(page, "ISAT").wait_for()
    type_into(page, "command", "step:0.9mm")
    type_into(page, "ISAT", "40")
    page.locator("[data-check='limit: current']").wait_for()
    assert "current" in coef(page, "limits reached")
