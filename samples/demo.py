"""The main job (`make demo`): the slide deck sheet, every slide preset by every default renderer.

    python samples/demo.py --out out [--size 512 256] [--preset NAME ...] [--jobs N]

The same as `python samples/sheets.py slides ARGS`: writes OUT/slides.png, .exr, .json, .csv, every
render as OUT/renders/<preset>-<renderer>.exr with its JSON scene record, and prints where the sheet is.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lab
import sheets

if __name__ == "__main__":
    sys.exit(sheets.main(["slides", *lab.arguments()]))
