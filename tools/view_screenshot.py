"""Take the README's screenshot of ``robocrane view`` (docs/img/view.png) with headless chromium.

Writes the page of ``robocrane view --case 2 --seed 3`` (the scripted planner), opens it in Debian's
chromium through playwright, pauses the animation at ``--at`` of the lift and saves the viewport::

    python tools/view_screenshot.py                      # docs/img/view.png, 1200 x 700, at 0.55
    python tools/view_screenshot.py --at 0.2 -o shot.png

Needs the view, env and dev extras and ``apt-get install chromium``.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

from robocrane.viewer import draw_lift, record_lift, write_html

FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"]
OUT = Path(__file__).resolve().parents[1] / "docs" / "img" / "view.png"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", type=int, default=2)
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--at", type=float, default=0.55, help="Fraction of the lift's duration shown.")
    parser.add_argument("--size", type=int, nargs=2, default=(1200, 700), metavar=("W", "H"))
    parser.add_argument("-o", "--out", type=Path, default=OUT)
    args = parser.parse_args()
    chromium = shutil.which("chromium")
    if chromium is None:
        raise SystemExit("chromium is not installed (apt-get install chromium)")
    record = record_lift(args.case, args.seed)
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as playwright:
        page_file = write_html(draw_lift(record), Path(tmp) / "lift.html")
        width, height = args.size
        context = playwright.chromium.launch_persistent_context(
            str(Path(tmp) / "profile"), executable_path=chromium, headless=True, args=FLAGS,
            viewport={"width": width, "height": height})
        page = context.new_page()
        page.goto(page_file.as_uri(), wait_until="load")
        page.wait_for_function("document.title.endsWith('commands)')")
        page.wait_for_timeout(500)
        page.evaluate(f"viewer.animator.pause(); viewer.animator.seek({args.at * float(record.t[-1])})")
        page.wait_for_timeout(500)
        page.screenshot(path=str(args.out))
        context.close()
    print(f"wrote {args.out} (case {args.case}, seed {args.seed}, {record.steps} steps, at {args.at:.2f} of the lift)")


if __name__ == "__main__":
    main()
