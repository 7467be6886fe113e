"""Driving the page in a headless Chromium, as the browser tests, the latency benchmark
and the screenshots do: the command started in a process of its own, the operating
system's Chromium launched by Playwright, and a probe in the page that times a slider
step to the frame that shows its plot.

Playwright is not a dependency of `servotwin app`; it comes with the `test` extra.
"""

import contextlib
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request

CHROMIUM = os.environ.get("SERVOTWIN_CHROMIUM", "/usr/bin/chromium")
# Headless, and no connection of Chromium's own (a closed network refuses them, slowly).
ARGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync")
START_TIMEOUT = 180.0  # [s] a first start compiles the kernels and loads Panel

# The time of the last keydown, and of the second animation frame after the position
# plot's data last changed: the frame that shows it.
PROBE = """() => {
  const source = Bokeh.documents[0].get_model_by_name('st-source-position');
  window.__st = {down: null, drawn: null};
  document.addEventListener('keydown', () => {
    window.__st.down = performance.now(); window.__st.drawn = null; }, true);
  source.properties.data.change.connect(() => {
    requestAnimationFrame(() => requestAnimationFrame(() => {
      window.__st.drawn = performance.now(); }));
  });
  return true;
}"""
# The position plot's time [ms] and full-model XJ [mm] as the page holds them.
POSITION = """() => {
  const d = Bokeh.documents[0].get_model_by_name('st-source-position').data;
  return {t: Array.from(d.t), xj: Array.from(d.y1)};
}"""


def chromium():
    """The Chromium to drive, or None."""
    return CHROMIUM if os.path.exists(CHROMIUM) or shutil.which(CHROMIUM) else None


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def served(args=(), log=os.devnull):
    """`servotwin app --port N [args]` in its own process; yields its URL once it answers."""
    port = free_port()
    with open(log, "w") as out:
        proc = subprocess.Popen([sys.executable, "-m", "servotwin.cli", "app", "--port",
                                 str(port), *args], stdout=out, stderr=subprocess.STDOUT)
    url = f"http://localhost:{port}/"
    try:
        _wait(proc, url)
        yield url
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def _wait(proc, url):
    deadline = time.monotonic() + START_TIMEOUT
    while True:
        if proc.poll() is not None:
            raise RuntimeError(f"servotwin app exited with status {proc.returncode}")
        try:
            urllib.request.urlopen(url, timeout=30).close()
            return
        except OSError:
            if time.monotonic() > deadline:
                raise RuntimeError(f"servotwin app did not answer in {START_TIMEOUT:g} s") \
                    from None
            time.sleep(0.5)


def slider_step(page, key="ArrowRight", timeout=60_000):
    """Press `key` on the slider (probe installed) and return the milliseconds from the
    keydown to the frame that shows the new plot."""
    page.locator(".st-slider .noUi-handle").first.focus()
    page.keyboard.press(key)
    page.wait_for_function("() => window.__st.drawn !== null", timeout=timeout)
    return page.evaluate("() => window.__st.drawn - window.__st.down")
