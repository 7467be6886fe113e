"""Latency of `servotwin app`: a step of the GAP slider to the frame that shows the
redrawn plot, in the operating system's Chromium (headless) driven by Playwright.

    python benchmarks/app_latency.py [--steps 30] [--screenshots docs/figures]

Starts `servotwin app` on a free port, loads the page, takes one step to warm up (the
first run of a new set), then `--steps` steps to and fro, each timed in the page from
the keydown to the second animation frame after the position plot's data arrived. The
target is 200 ms. Server and browser share the machine's cores: the load average is
printed beside the figures, since on a busy machine it, not the app, sets the time.

It also times the server's share in this process: the page's slider handler (set, run
the full model and its equivalent, checks, curves and widgets updated) without a
browser.

With --screenshots DIR it also writes app_ehsa.png (the default EHSA) and
app_ema_current_limit.png (the default EMA with ISAT = 40 A on a 0.9 mm step).
"""

import argparse
import os
import statistics
import time

from playwright.sync_api import expect, sync_playwright

from servotwin.app import browser as tools

WAIT = 120_000  # [ms]


def measure(page, steps):
    """(first step, [later steps]) in ms of wall time, and the browser's main-thread task
    time per later step [ms] (Chrome's TaskDuration; on a busy machine it includes the
    time the thread waited for a core)."""
    page.evaluate(tools.PROBE)
    warm = tools.slider_step(page, "ArrowRight", WAIT)
    cdp = page.context.new_cdp_session(page)
    cdp.send("Performance.enable")
    before = _task_seconds(cdp)
    times = [tools.slider_step(page, "ArrowLeft" if k % 4 in (0, 1) else "ArrowRight", WAIT)
             for k in range(steps)]
    cpu = (_task_seconds(cdp) - before) / steps * 1e3
    return warm, times, cpu


def _task_seconds(cdp):
    metrics = cdp.send("Performance.getMetrics")["metrics"]
    return next(m["value"] for m in metrics if m["name"] == "TaskDuration")


def server_share(steps):
    """Milliseconds of the page's slider handler per step, in this process: (wall, CPU)."""
    from servotwin.app.explorer import Explorer
    from servotwin.app.page import Page

    page = Page(Explorer())
    options = page.slider.options
    centre = options.index(page.slider.value)
    wall, cpu = [], []
    for k in range(steps + 1):
        start, start_cpu = time.perf_counter(), time.process_time()
        page.slider.value = options[centre + (1 if k % 2 == 0 else 0)]
        wall.append((time.perf_counter() - start) * 1e3)
        cpu.append((time.process_time() - start_cpu) * 1e3)
    return wall[1:], cpu[1:]


def screenshots(page, folder):
    page.screenshot(path=os.path.join(folder, "app_ehsa.png"), full_page=True)
    page.get_by_role("button", name="EMA").click()
    page.locator(".st-field-ISAT input").wait_for(timeout=WAIT)
    for name, text in (("command", "step:0.9mm"), ("ISAT", "40")):
        box = page.locator(f".st-field-{name} input")
        box.fill(text)
        box.press("Enter")
    expect(page.locator("[data-check='limit: current']")).to_have_count(1, timeout=WAIT)
    page.wait_for_timeout(1000)  # the last frame painted
    page.screenshot(path=os.path.join(folder, "app_ema_current_limit.png"), full_page=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--screenshots", metavar="DIR")
    args = ap.parse_args()
    if tools.chromium() is None:
        raise SystemExit(f"no Chromium at {tools.CHROMIUM}: apt-get install chromium")
    with tools.served() as url, sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=tools.chromium(), args=list(tools.ARGS))
        page = b.new_page(viewport={"width": 1500, "height": 1250})
        page.goto(url, timeout=WAIT)
        page.locator("[data-coef='Krel']").wait_for(timeout=WAIT)
        load_before = os.getloadavg()[0]
        warm, times, browser_cpu = measure(page, args.steps)
        load_after = os.getloadavg()[0]
        if args.screenshots:
            page.reload(timeout=WAIT)
            page.locator("[data-coef='Krel']").wait_for(timeout=WAIT)
            page.wait_for_timeout(1000)
            screenshots(page, args.screenshots)
        b.close()
    times.sort()
    p90 = times[min(len(times) - 1, round(0.9 * (len(times) - 1)))]
    print(f"slider step -> redrawn plot, {len(times)} steps: median "
          f"{statistics.median(times):.0f} ms, min {times[0]:.0f} ms, p90 {p90:.0f} ms, "
          f"max {times[-1]:.0f} ms (first step {warm:.0f} ms; target 200 ms)")
    wall, cpu = server_share(args.steps)
    print(f"the server's handler per step: median {statistics.median(wall):.1f} ms wall, "
          f"{statistics.median(cpu):.1f} ms CPU (in this process, no browser); the "
          f"browser's main thread: {browser_cpu:.0f} ms of tasks per step")
    print(f"load average {load_before:.1f} before, {load_after:.1f} after, on "
          f"{os.cpu_count()} cores")


if __name__ == "__main__":
    main()
