"""The page's goals, timed in the browser: a real `termscope serve` (3D view on) and
Debian's headless chromium through Playwright, on this machine.

* first load: from the navigation's start to an interactive Stanford zero map (the page ready,
  the map drawn for the Stanford arm, not marked stale). Goal ≤ 3 s.
* every library arm: from picking it in the list to its zero map (drawn for it, not stale).
  Goal ≤ 3 s each, iiwa7 included. Also printed: until its derivation is shown (operation
  counts and equations: the page settled).
* threshold: from the slider's input event to the plots redrawn (every Plotly call the event
  made resolved, then the next animation frame: painted). Goal ≤ 200 ms. Timed twice: with the
  page as the analysis leaves it (at 1400×900 the top of F1 in view), then scrolled so that the
  slider is at the top of the window and F1–F3 are in view under it (three plots to redraw).
  Printed with each: the median CPU time per step of the browser's renderer processes and of
  its GPU process (/proc), which the machine's other work inflates far less than the times.

Conditions, printed with each figure: *cold* = a server started for this run (its caches
empty, apart from what it warms by itself at start), the page opened as soon as /api/health
answers, in a fresh browser profile; *warm* = the same server again with its caches filled,
in a new page of a fresh browser profile (nothing cached in the browser either). The 3D view
is on and rendered by SwiftShader (software WebGL: it takes CPU a real GPU would not).

The page is composited through SwiftShader as well (chromium's GPU compositing on software
GL), the condition of every run in docs/page-benchmarks.md. No real browser does that (a GPU
composites in hardware; without one, Chrome composites in software):
``TERMSCOPE_BENCH_COMPOSITING=software`` adds ``--disable-gpu-compositing``, the page
composited in software as on a machine without a GPU, the 3D view's WebGL still on SwiftShader.

    .venv/bin/python -m benchmarks.run page
    TERMSCOPE_BENCH_COMPOSITING=software .venv/bin/python -m benchmarks.run page
"""

from __future__ import annotations

import os
import shutil
import signal
import statistics
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import httpx

from app.arm_files import library_arms
from benchmarks.timing import verdict
from tests.web.helpers import free_port, start_server

CHROMIUM_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]
COMPOSITING = os.environ.get("TERMSCOPE_BENCH_COMPOSITING", "gpu")
"""How chromium composites the page: "gpu" (through SwiftShader: every run's condition so far)
or "software" (as on a machine without a GPU)."""
VIEWPORT = {"width": 1400, "height": 900}
LOAD_GOAL = 3.0
PICK_GOAL = 3.0
THRESHOLD_GOAL = 0.200
TIMEOUT_MS = 180_000

ZERO_MAP_OF = """title => {
    const s = window.termscope?.state;
    const map = document.querySelector('#zeromap');
    const drawn = document.body.dataset.ready === '1' && s && s.zeros && s.checked
        && s.checked.arm.name === title && map && !map.classList.contains('stale')
        && map.querySelector('.cell');
    return drawn ? performance.now() : false;
}"""
"""The time (performance.now(), ms from the navigation's start) once the zero map shown is
the interactive one of the arm titled ``title``; false before."""

DERIVED_OF = """title => (window.termscope?.state.done || '').startsWith(title + '|')
    ? performance.now() : false"""
"""The time once the derivation of the arm titled ``title`` is shown (the page settled)."""

PICK = """name => {
    const select = document.querySelector('#arm-select');
    select.value = name;
    const began = performance.now();
    select.dispatchEvent(new Event('change', {bubbles: true}));
    return began;
}"""

SLIDE = """async value => {
    // every Plotly call the input event makes, to wait for its promise
    const calls = [];
    const names = [];
    const original = {};
    for (const name of ['react', 'relayout', 'restyle', 'newPlot', 'update']) {
        original[name] = window.Plotly[name];
        window.Plotly[name] = (...args) => {
            const done = original[name].apply(window.Plotly, args);
            calls.push(done);
            names.push(name);
            return done;
        };
    }
    const frame = () => new Promise(requestAnimationFrame);
    const slider = document.querySelector('#threshold');
    slider.value = String(value);
    const began = performance.now();
    slider.dispatchEvent(new Event('input', {bubbles: true}));
    await Promise.all(calls);
    await frame();  // the frame with the change in it
    await frame();  // ... painted
    const shown = performance.now() - began;
    Object.assign(window.Plotly, original);
    return [shown, names.join('+') || 'none'];
}"""
"""Moves the threshold slider to ``value`` and times the redraw: [ms to the plots redrawn and
painted, the Plotly calls the input event made]. (The tables' request, sent 300 ms after the
slider stops, redraws the plots once more with the server's F̂: not part of the figure.)"""


@contextmanager
def served() -> Iterator[str]:
    """A fresh `termscope serve` (3D view on) in a temporary data folder; its base URL."""
    port = free_port()
    with tempfile.TemporaryDirectory(prefix="termscope-bench-page-") as data_dir:
        server = start_server(data_dir, port, TERMSCOPE_VIEW="1", TERMSCOPE_WARM_LIBRARY="1")
        try:
            yield f"http://127.0.0.1:{port}"
        finally:
            os.killpg(server.pid, signal.SIGTERM)
            server.wait(timeout=30)


def titles(base: str) -> dict[str, str]:
    """Each library arm's title (its name in the arm file)."""
    return {name: httpx.get(f"{base}/api/arms/{name}", timeout=30).json()["name"]
            for name in library_arms()}


def wait_time(page: Any, script: str, arg: str) -> float:
    """performance.now() (ms) at the first animation frame where ``script(arg)`` holds."""
    handle = page.wait_for_function(script, arg=arg, polling="raf", timeout=TIMEOUT_MS)
    return float(handle.json_value())


def first_load(browser: Any, base: str) -> tuple[Any, Any, dict[str, float]]:
    """Open the page on the Stanford arm in a fresh profile: (context, page, seconds from the
    navigation's start to the zero map and to the derivation shown)."""
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    page.goto(f"{base}/?arm=stanford")
    zero_map = wait_time(page, ZERO_MAP_OF, "Stanford arm")
    derived = wait_time(page, DERIVED_OF, "Stanford arm")
    return context, page, {"zero map": zero_map / 1000, "derived": derived / 1000}


def pick(page: Any, name: str, title: str) -> dict[str, float]:
    """Pick ``name`` in the arm list: seconds to its zero map and to its derivation shown."""
    began = float(page.evaluate(PICK, name))
    zero_map = wait_time(page, ZERO_MAP_OF, title)
    derived = wait_time(page, DERIVED_OF, title)
    return {"zero map": (zero_map - began) / 1000, "derived": (derived - began) / 1000}


SCROLL_TO_SLIDER = """() => {
    const slider = document.querySelector('#threshold');
    window.scrollBy(0, slider.getBoundingClientRect().top - 100);
    const box = slider.getBoundingClientRect();
    const shown = [1, 2, 3, 4, 5, 6].filter(j => {
        const plot = document.querySelector('#plot-F' + j).getBoundingClientRect();
        return plot.bottom > 0 && plot.top < window.innerHeight;
    }).map(j => 'F' + j).join(', ');
    return [shown, box.left + box.width / 2, box.top + box.height / 2];
}"""
"""Scrolls the slider to 100 px from the window's top: [the plots then in view, the slider's
centre]."""


def analyse(page: Any) -> None:
    """Analyse the Stanford arm's default motion (the Motion & significance tab)."""
    page.click("nav.tabs [data-tab='analysis']")
    page.click("#run-significance")
    page.wait_for_selector("#plot-F1 .main-svg", timeout=TIMEOUT_MS)
    page.wait_for_timeout(500)


def _descendants() -> list[int]:
    """The processes under this one (Playwright's driver, the browser and its children)."""
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as stat:
                parent = int(stat.read().rsplit(")", 1)[1].split()[1])
        except OSError:
            continue
        children.setdefault(parent, []).append(int(entry))
    found, todo = [], [os.getpid()]
    while todo:
        for child in children.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


def browser_cpu() -> tuple[float, float]:
    """CPU seconds so far (user + system, from /proc) of the browser's renderer processes
    (the page's and the 3D view's frame) and of its GPU process (SwiftShader's drawing):
    a figure the other work on a shared machine inflates far less than wall-clock time.
    (0, 0) without /proc."""
    if not os.path.isdir("/proc"):
        return 0.0, 0.0
    tick = os.sysconf("SC_CLK_TCK")
    renderers = gpu = 0.0
    for pid in _descendants():
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as cmdline:
                command = cmdline.read()
            with open(f"/proc/{pid}/stat") as stat:
                fields = stat.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        seconds = (int(fields[11]) + int(fields[12])) / tick
        if b"--type=renderer" in command:
            renderers += seconds
        elif b"--type=gpu-process" in command:
            gpu += seconds
    return renderers, gpu


def slide(page: Any) -> list[tuple[float, str, float, float]]:
    """Move the threshold slider across its range, one step at a time: [(seconds, Plotly
    calls, renderer CPU seconds, GPU process CPU seconds)] per step (browser_cpu)."""
    steps = []
    for value in [40, 30, 20, 60, 70, 80, 90, 55, 45, 50]:
        before = browser_cpu()
        shown, calls = page.evaluate(SLIDE, value)
        after = browser_cpu()
        steps.append((shown / 1000, calls, after[0] - before[0], after[1] - before[1]))
        # the tables' request (300 ms after the slider stops) answered and drawn
        page.wait_for_function("() => !document.querySelector('#ranking-box.stale')",
                               timeout=TIMEOUT_MS)
        page.wait_for_timeout(300)
    return steps


def cpu_words(steps: list[tuple[float, str, float, float]]) -> str:
    """The steps' median CPU, in words."""
    renderers = statistics.median(step[2] for step in steps)
    gpu = statistics.median(step[3] for step in steps)
    return (f"CPU per step, median: renderers {1000 * renderers:.0f} ms, GPU process "
            f"{1000 * gpu:.0f} ms")


def report_load(label: str, times: dict[str, float]) -> None:
    print(f"  first load, {label:5s}: zero map {times['zero map']:6.2f} s "
          f"{verdict(times['zero map'] <= LOAD_GOAL)}  (derivation shown "
          f"{times['derived']:6.2f} s)")


def report_picks(label: str, picks: dict[str, dict[str, float]]) -> None:
    for name, times in picks.items():
        print(f"  pick {name:11s} {label:5s}: zero map {times['zero map']:6.2f} s "
              f"{verdict(times['zero map'] <= PICK_GOAL)}  (derivation shown "
              f"{times['derived']:6.2f} s)")


def main() -> None:
    from playwright.sync_api import sync_playwright

    executable = shutil.which("chromium")
    if executable is None:
        raise RuntimeError("Debian's chromium is not installed (make browser installs it)")
    if COMPOSITING not in ("software", "gpu"):
        raise RuntimeError(f"TERMSCOPE_BENCH_COMPOSITING={COMPOSITING!r}: software or gpu")
    print(f"the page in headless chromium {VIEWPORT['width']}x{VIEWPORT['height']}, 3D view on "
          f"(WebGL by SwiftShader), the page composited "
          f"{'in software' if COMPOSITING == 'software' else 'through SwiftShader'}; cold = a "
          "server just started, page opened once /api/health answers; warm = the same server "
          "again, a fresh browser profile")
    print(f"load average at start (1, 5, 15 min, 2 cores): "
          f"{', '.join(f'{value:.1f}' for value in os.getloadavg())}")
    print(f"goals: first load <= {LOAD_GOAL:g} s, arm pick to its zero map <= {PICK_GOAL:g} s, "
          f"threshold slider to plots redrawn <= {1000 * THRESHOLD_GOAL:g} ms")
    with served() as base, sync_playwright() as playwright:
        started = time.monotonic()
        args = [*CHROMIUM_ARGS, *(["--disable-gpu-compositing"] if COMPOSITING == "software"
                                  else [])]
        browser = playwright.chromium.launch(executable_path=executable, headless=True,
                                             args=args)
        context, page, cold = first_load(browser, base)
        names = titles(base)
        order = [name for name in names if name != "stanford"] + ["stanford"]
        cold_picks = {name: pick(page, name, names[name]) for name in order}
        context.close()
        report_load("cold", cold)
        report_picks("cold", cold_picks)
        context, page, warm = first_load(browser, base)
        warm_picks = {name: pick(page, name, names[name]) for name in order}
        report_load("warm", warm)
        report_picks("warm", warm_picks)
        analyse(page)
        steps = slide(page)
        in_view, x, y = page.evaluate(SCROLL_TO_SLIDER)
        page.mouse.move(x, y)  # the pointer on the slider, as when it is dragged (not on a plot)
        page.wait_for_timeout(1500)  # the plots scrolled into view drawn, the page still
        scrolled = slide(page)
        context.close()
        browser.close()
        first, rest = steps[0][0], [step[0] for step in steps[1:]]
        worst, median = max(rest), statistics.median(rest)
        print(f"  threshold slider to the plots redrawn, Stanford, 300 samples (warm): first "
              f"step after the analysis {1000 * first:6.1f} ms {verdict(first <= THRESHOLD_GOAL)}"
              f"; the {len(rest)} steps after it: median {1000 * median:6.1f} ms, worst "
              f"{1000 * worst:6.1f} ms {verdict(worst <= THRESHOLD_GOAL)}  (Plotly calls per "
              f"step: {', '.join(sorted({step[1] for step in steps}))}; {cpu_words(steps[1:])})")
        times = [step[0] for step in scrolled]
        print(f"  the same, scrolled to the slider ({in_view} in view): {len(times)} steps, "
              f"median {1000 * statistics.median(times):6.1f} ms, worst "
              f"{1000 * max(times):6.1f} ms {verdict(max(times) <= THRESHOLD_GOAL)}  (Plotly "
              f"calls per step: {', '.join(sorted({step[1] for step in scrolled}))}; "
              f"{cpu_words(scrolled)})")
        print(f"  (the whole run: {time.monotonic() - started:.1f} s; load average now "
              f"{os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
