"""The main job (`make demo`): the slide deck sheet, every slide preset by every default renderer.

    python samples/demo.py --out out [--size 512 256] [--preset NAME ...] [--jobs N]

The same as `python samples/sheets.py slides --size 256 128 ARGS`: the cells of the README's picture
(docs/slides.png) unless --size says otherwise; `--size 512 256` is the detailed deck (docs/speed.md has
the time of each). Writes OUT/slides.png, .exr, .json, .csv, every render as
OUT/renders/<preset>-<renderer>.exr with its JSON scene record, and prints where the sheet is.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lab
import sheets

PICTURE = ("--size", "256", "128")  # the README picture's cells

if __name__ == "__main__":
    argv = lab.arguments()
    sys.exit(sheets.main(["slides", *([] if "--size" in argv else PICTURE), *argv]))
