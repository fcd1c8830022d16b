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


SERVER_STAGES = ("apply_ms", "engine_ms", "classes_ms", "robot_ms", "arrays_ms")
PAGE_STAGES = ("decode", "images", "panel", "draw")


def per_change(page, start, steps, dx):
    """Drag from ``start`` by ``dx`` page px per step, waiting for each frame; what each cost."""
    page.mouse.move(*start)
    page.mouse.down()
    x, y = start[0] + 6 * (1 if dx > 0 else -1), start[1]  # past the 3 px that start a drag
    moves = []
    for _ in range(steps + 1):
        moves.append((x, y))
        x += dx
    result = timed(page, moves, page.mouse.move)
    page.mouse.up()
    return result


def rapid(page, start, moves, dx):
    """``moves`` pointer moves of a drag without waiting (as a fast hand does): how many frames
    the page drew for them and the time from the first change sent to the paint of the last."""
    sent, drawn = page.evaluate("[mcdprViewer.sent, mcdprViewer.frames.length]")
    page.mouse.move(*start)
    page.mouse.down()
    for k in range(1, moves + 1):
        page.mouse.move(start[0] + dx * (3 + k), start[1])
    page.mouse.up()
    settle(page)
    page.wait_for_function(f"mcdprViewer.latencies.length && mcdprViewer.latencySeqs.at(-1) == {sent + moves}")
    first, last = sent + 1, sent + moves
    span = page.evaluate(
        f"mcdprViewer.sentTimes[{last}] + mcdprViewer.latencies.at(-1) - mcdprViewer.sentTimes[{first}]"
    )
    frames = page.evaluate(f"mcdprViewer.frames.slice({drawn})")
    assert frames == sorted(frames) and frames[-1] == last, frames  # never an older frame after a newer
    return {"changes": page.evaluate("mcdprViewer.sent") - sent, "frames": len(frames), "ms": span}


def per_click(page, points):
    """Click each page point (a new pose: the map is reused), waiting for each frame."""
    return timed(page, [(x, y) for x, y in points], page.mouse.click, skip=0)


def timed(page, points, act, skip=1):
    """``act(x, y)`` at each point, waiting for its frame; latencies, server and page stages (ms).

    The first ``skip`` actions are not counted (the move that starts a drag)."""
    server, stages = [], []
    for k, (x, y) in enumerate(points):
        sent, done = page.evaluate("[mcdprViewer.sent, mcdprViewer.latencies.length]")
        act(x, y)
        header = settle(page, after=sent)
        page.wait_for_function(f"mcdprViewer.latencies.length > {done}")
        if k >= skip:
            server.append(1000 * header["server_seconds"])
            stages.append(header["stages"])
    n = len(points) - skip
    lat = page.evaluate("mcdprViewer.latencies")[-n:]
    own = page.evaluate("mcdprViewer.pageTimes")[-n:]
    page_stages = page.evaluate("mcdprViewer.pageStages")[-n:]
    return {"lat": lat, "server": server, "own": own, "stages": stages, "page": page_stages}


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
            rows.append(("drag a base, classes", per_change(page, base_point(page, 1), args.steps, -2)))
            shots["viewer_classes.png"] = page.screenshot()
            page.check("input[name=mode][value=margin]")
            settle(page)
            rows.append(("drag a base, margin heat map", per_change(page, base_point(page, 1), args.steps, 2)))
            shots["viewer_margin.png"] = page.screenshot()
            page.check("input[name=mode][value=classes]")
            settle(page)
            page.mouse.click(*page.evaluate("mcdprViewer.toPage(1.0, 0.62)"))
            settle(page)
            case = per_change(page, base_point(page, 0), args.steps, 1)
            rows.append(("drag a base, classes + a pose (A_1, A_2, tensions)", case))
            points = [
                page.evaluate(f"mcdprViewer.toPage({0.5 + 0.025 * k}, {0.3 + 0.01 * k})") for k in range(args.steps)
            ]
            rows.append(("click a pose (the map is reused)", per_click(page, points)))
            page.mouse.click(*page.evaluate("mcdprViewer.toPage(1.0, 0.62)"))
            settle(page)
            burst = rapid(page, base_point(page, 1), 50, -2)
            page.set_viewport_size({"width": 1400, "height": 1250})
            page.mouse.click(*page.evaluate("mcdprViewer.toPage(1.0, 0.62)"))
            settle(page)
            shots["viewer_pose.png"] = page.screenshot()
            problems = list(page.problems)
            page.close()
        with viewer_server(mcdpr.example_path("warehouse")) as url:
            page = open_viewer(browser, url, height=1000)
            per_change(page, base_point(page, 1), 3, -2)  # warm-up
            case = per_change(page, base_point(page, 1), args.steps, -2)
            rows.append(("warehouse (obstacles, bodies, lengths): drag a base", case))
            page.mouse.click(*page.evaluate("mcdprViewer.toPage(1.0, 0.15)"))
            settle(page)
            shots["viewer_conditions.png"] = page.screenshot()
            problems += page.problems
            page.close()
        with viewer_server(mcdpr.example_path("fastkit_like")) as url:
            page = open_viewer(browser, url, height=1000)
            type_into(page, "view.slices", "0.5, 0.9, 1.3")
            type_into(page, "pose", "0.3 0 0.9 0 0 0.2")
            start = page.evaluate("mcdprViewer.toPage3([1.5, 0, 0])")
            case = per_change(page, start, max(5, args.steps // 4), 1)
            rows.append(("spatial: drag a base, 3 slices of 60 x 40 (+ a 6-D pose)", case))
            shots["viewer_spatial.png"] = page.screenshot()
            problems += page.problems
            page.close()
        with viewer_server(mcdpr.example_path("warehouse_3d")) as url:
            page = open_viewer(browser, url, height=1000)
            type_into(page, "view.slices", "0.4, 1.0")
            type_into(page, "pose", "0 0 0.45 0 0 0")
            shots["viewer_spatial_conditions.png"] = page.screenshot()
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
    for name, case in rows:
        med, p90, worst = summary(case["lat"])
        ratio = f"{med / e_med:.1f}×" if "spatial" not in name else "—"
        server, own = statistics.median(case["server"]), statistics.median(case["own"])
        cells = f"{med:.0f} | {p90:.0f} | {worst:.0f} | {server:.0f} | {own:.0f}"
        lines.append(f"| {name} | {cells} | {ratio} |")
    med, p90, worst = summary(engine)
    lines.append(
        f"| baseline: `mcdpr.compute_workspace` alone, same grid | {med:.1f} | {p90:.1f} | {worst:.1f} | — | — | 1× |"
    )
    lines += [
        "",
        "Per stage, median ms per change (server: applying and validating the change, the engine's map,"
        " the class areas, the robot's drawing data, the binary arrays; page: decoding the message,"
        " colouring the map's cells, the side panel, drawing the canvas; the rest: the WebSocket both ways,"
        " waiting for a CPU and for the next display frame):",
        "",
        "| case | apply | engine | classes | robot | arrays | decode | colour cells | panel | draw | rest |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, case in rows:
        cells = [statistics.median(s.get(key, 0.0) for s in case["stages"]) for key in SERVER_STAGES]
        cells += [statistics.median(s[key] for s in case["page"]) for key in PAGE_STAGES]
        spent = zip(case["lat"], case["server"], case["stages"], case["own"], strict=True)
        rest = [lat - srv - st.get("arrays_ms", 0.0) - own for lat, srv, st, own in spent]
        cells.append(statistics.median(rest))
        lines.append(f"| {name} | " + " | ".join(f"{v:.1f}" for v in cells) + " |")
    lines += [
        "",
        f"A fast drag: {burst['changes']} pointer moves of base M2 sent without waiting took "
        f"{burst['ms']:.0f} ms from the first change sent to the paint of the last one's frame; the page"
        f" drew {burst['frames']} frames for them (the server applies the changes that wait while it"
        " computes and draws only the state after the last), each newer than the one before.",
    ]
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
