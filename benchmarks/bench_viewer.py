"""Latency of `mcdpr view` per change, measured in the browser (Debian's headless Chromium).

A change is one real pointer move of a drag (Playwright's mouse), sent by the page on the
WebSocket; its latency is the page's own measure, from sending the change to the paint of the
frame that includes it (`window.mcdprViewer.latencies`). Each change waits for its frame before
the next, so these are per-change latencies, not throughput. Side by side, in the same run, the
baseline: `mcdpr.compute_workspace` on the same 300 x 200 grid called directly in this process.

    .venv/bin/python benchmarks/bench_viewer.py            # print the table
    .venv/bin/python benchmarks/bench_viewer.py --write    # also write it into docs/viewer.md and
                                                           # the screenshots into docs/images/

Needs /usr/bin/chromium and the test extra (playwright).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import mcdpr

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from browser import chromium, open_viewer, settle, viewer_server, why_no_browser  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
START, END = "<!-- bench:start -->", "<!-- bench:end -->"


def per_change(page, start, steps, dx):
    """Drag from ``start`` by ``dx`` page px per step, waiting for each frame; latencies (ms)."""
    page.mouse.move(*start)
    page.mouse.down()
    x, y = start[0] + 6 * (1 if dx > 0 else -1), start[1]  # past the 3 px that start a drag
    server = []
    for k in range(steps + 1):
        sent, done = page.evaluate("[mcdprViewer.sent, mcdprViewer.latencies.length]")
        page.mouse.move(x, y)
        header = settle(page, after=sent)
        page.wait_for_function(f"mcdprViewer.latencies.length > {done}")
        if k:  # the move that starts the drag is not counted
            server.append(1000 * header["server_seconds"])
        x += dx
    page.mouse.up()
    lat = page.evaluate("mcdprViewer.latencies")[-steps:]
    own = page.evaluate("mcdprViewer.pageTimes")[-steps:]
    return lat, server, own


def summary(values):
    values = sorted(values)
    return statistics.median(values), values[int(0.9 * (len(values) - 1))], values[-1]


def base_point(page, j):
    base = page.evaluate("mcdprViewer.header.robot.bases")[j]
    xs = [c[0] for c in base["contacts"]]
    return page.evaluate(f"mcdprViewer.toPage({(min(xs) + max(xs)) / 2}, {base['contacts'][0][1] + 0.03})")


def type_into(page, field, value):
    box = page.locator(f'input[data-field="{field}"]')
    box.fill(value)
    box.press("Enter")
    return settle(page)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=40, help="changes per case")
    parser.add_argument(
        "--write", action="store_true", help="write docs/viewer.md's table and docs/images/viewer_*.png"
    )
    args = parser.parse_args(argv)
    why = why_no_browser()
    if why:
        print(f"bench_viewer: {why}", file=sys.stderr)
        return 2
    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    rows = []
    shots = {}
    with chromium() as browser:
        with viewer_server(mcdpr.example_path("two_bases_four_cables")) as url:
            page = open_viewer(browser, url, height=1000)
            view = page.evaluate("mcdprViewer.header.view")
            per_change(page, base_point(page, 1), 3, -2)  # warm-up
            lat, server, own = per_change(page, base_point(page, 1), args.steps, -2)
            rows.append(("drag a base, classes", lat, server, own))
            shots["viewer_classes.png"] = page.screenshot()
            page.check("input[name=mode][value=margin]")
            settle(page)
            lat, server, own = per_change(page, base_point(page, 1), args.steps, 2)
            rows.append(("drag a base, margin heat map", lat, server, own))
            shots["viewer_margin.png"] = page.screenshot()
            page.check("input[name=mode][value=classes]")
            settle(page)
            page.mouse.click(*page.evaluate("mcdprViewer.toPage(1.0, 0.62)"))
            settle(page)
            lat, server, own = per_change(page, base_point(page, 0), args.steps, 1)
            rows.append(("drag a base, classes + a pose (A_1, A_2, tensions)", lat, server, own))
            page.set_viewport_size({"width": 1400, "height": 1250})
            settle(page)
            shots["viewer_pose.png"] = page.screenshot()
            problems = list(page.problems)
            page.close()
        with viewer_server(mcdpr.example_path("fastkit_like")) as url:
            page = open_viewer(browser, url, height=1000)
            type_into(page, "view.slices", "0.5, 0.9, 1.3")
            type_into(page, "pose", "0.3 0 0.9 0 0 0.2")
            start = page.evaluate("mcdprViewer.toPage3([1.5, 0, 0])")
            lat, server, own = per_change(page, start, max(5, args.steps // 4), 1)
            rows.append(("spatial: drag a base, 3 slices of 60 x 40 (+ a 6-D pose)", lat, server, own))
            shots["viewer_spatial.png"] = page.screenshot()
            problems += page.problems
            page.close()
    # The baseline, in the same run: the engine's map alone, in this process.
    grid = {"x_range": tuple(view["x_range"]), "y_range": tuple(view["y_range"]), "resolution": (300, 200)}
    mcdpr.compute_workspace(robot, **grid)
    engine = []
    for _ in range(args.steps):
        t = time.perf_counter()
        mcdpr.compute_workspace(robot, **grid)
        engine.append(1000 * (time.perf_counter() - t))
    load = os.getloadavg()
    lines = [
        f"Measured with `.venv/bin/python benchmarks/bench_viewer.py` ({args.steps} changes per case, "
        f"each waiting for its frame; load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on "
        f"{os.cpu_count()} cores shared with other work). Latency: change sent → its frame painted, "
        "in the page; server: the batch's analysis and encoding; page: decoding, images, panel and drawing.",
        "",
        "| case (300 × 200 map unless said) | latency median (ms) | p90 (ms) | max (ms) | server median (ms) "
        "| page median (ms) | median / engine alone |",
        "|---|---|---|---|---|---|---|",
    ]
    e_med = statistics.median(engine)
    for name, lat, server, own in rows:
        med, p90, worst = summary(lat)
        ratio = f"{med / e_med:.1f}×" if "spatial" not in name else "—"
        cells = f"{med:.0f} | {p90:.0f} | {worst:.0f} | {statistics.median(server):.0f} | {statistics.median(own):.0f}"
        lines.append(f"| {name} | {cells} | {ratio} |")
    med, p90, worst = summary(engine)
    lines.append(
        f"| baseline: `mcdpr.compute_workspace` alone, same grid | {med:.1f} | {p90:.1f} | {worst:.1f} | — | — | 1× |"
    )
    text = "\n".join(lines)
    print(text)
    if problems:
        print("console errors:", problems, file=sys.stderr)
        return 1
    if args.write:
        doc = DOCS / "viewer.md"
        old = doc.read_text()
        if START not in old:
            old = old.rstrip() + "\n\n" + START + "\n" + END + "\n"
        head, rest = old.split(START, 1)
        _, tail = rest.split(END, 1)
        doc.write_text(head + START + "\n" + text + "\n" + END + tail)
        for name, png in shots.items():
            (DOCS / "images" / name).write_bytes(png)
        print(f"wrote {doc} and {', '.join(shots)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
