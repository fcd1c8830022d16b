"""Draw the gallery's pictures (docs/images/gallery/) with the command line, as a user would.

Run from the repository root: ``.venv/bin/python docs/api/make_gallery.py`` (about a minute).
"""

from __future__ import annotations

from pathlib import Path

from mcdpr.cli import main

OUT = Path(__file__).resolve().parent.parent / "images" / "gallery"


def run(*argv) -> None:
    code = main([str(a) for a in argv])
    if code:
        raise SystemExit(code)


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    run("figures", "--out", OUT)
    four = "examples/two_bases_four_cables.yaml"
    run("workspace", four, "--palette", "colorblind", "-o", OUT / "workspace_colorblind.png")
    run("aws", four, "--pose", 1.0, 0.5, "-o", OUT / "aws_planar.png")
    run("aws", "examples/four_bases_eight_cables.yaml", "--pose", 0, 0, 1, 0, 0, 0, "-o", OUT / "aws_spatial.png")
    run("workspace", "examples/fastkit_like.yaml", "-o", OUT / "workspace_spatial.png")
    run("trajectory", four, "examples/trajectory_tipping.csv", "-o", OUT / "trajectory.png")
