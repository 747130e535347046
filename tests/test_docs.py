"""The docs hold (no bpy): the README stays a quickstart, every link names a file in the repository, and
every lecture id the code and the docs cite has its entry in docs/lecture.md."""

import os
import re
from pathlib import Path

import pytest

from illumination_lab.core import presets, reflection

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
LECTURE = ROOT / "docs" / "lecture.md"
DOCS = [README, *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"!?\[[^\]]*\]\(\s*([^)\s]+)[^)]*\)")  # [text](target "title"); the text may wrap
ID = r"[STF]\d{1,2}[ab]?"
CITED = re.compile(r"\b(?:S\d{1,2}[ab]?|T\d|F[1-9])\b")  # F0, F82: Fresnel's, not the lecture's figures


def text_files():
    """README, docs and every Python file of the checkout but this one (not its venvs, outputs, caches)."""
    for top, dirs, files in os.walk(ROOT):
        dirs[:] = [d for d in dirs if not d.startswith(".") and d not in ("out", "dist", "__pycache__")]
        for name in files:
            if name.endswith((".py", ".md")) and Path(top, name) != Path(__file__).resolve():
                yield Path(top, name)


def lecture_entries() -> set[str]:
    """What docs/lecture.md defines: headings `### S7.`, bold items `**S16a.`, and every table row's first
    cell (the figures F1-F6, the papers the presets cite)."""
    text = LECTURE.read_text(encoding="utf-8")
    entries = set(re.findall(rf"^#+ ({ID})\.", text, re.M)) | set(re.findall(rf"\*\*({ID})\.", text))
    return entries | {cell.strip() for cell in re.findall(r"^\|([^|]+)\|", text, re.M)}


def expand(citation: str) -> list[str]:
    """'S5-S6' -> S5, S6; 'T4' -> T4; anything else (a paper) as it is."""
    m = re.fullmatch(rf"({ID})-({ID})", citation)
    if not m:
        return [citation]
    (kind, lo), (_, hi) = (re.match(r"([STF])(\d+)", part).groups() for part in m.groups())
    return [f"{kind}{i}" for i in range(int(lo), int(hi) + 1)]


def test_the_readme_is_a_quickstart():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 150, f"README.md has {len(lines)} lines; move prose to docs/"
    long = [f"README.md:{i}: {len(line)} characters" for i, line in enumerate(lines, 1) if len(line) >= 110]
    assert not long, long


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_link_names_a_file_in_the_repository(doc):
    bad = []
    for target in LINK.findall(doc.read_text(encoding="utf-8")):
        path = target.split("#")[0]
        if not path:  # an anchor in the same page
            continue
        resolved = (doc.parent / path).resolve()
        if "://" in path or path.startswith("mailto:") or not resolved.is_relative_to(ROOT):
            bad.append(f"{target}: outside the repository")
        elif not resolved.exists():
            bad.append(f"{target}: no such file")
    assert not bad, f"{doc.relative_to(ROOT)}: {bad}"


def test_nothing_cites_the_workspace_outside_the_repository():
    """A clone has no ../shared: the lecture is docs/lecture.md."""
    hits = [
        f"{path.relative_to(ROOT)}:{i}"
        for path in text_files()
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if "../shared" in line or "SLIDES.md" in line
    ]
    assert not hits, hits


def test_every_preset_cites_an_entry_of_the_lecture():
    entries = lecture_entries()
    missing = {
        f"{name}: {cited}"
        for name, preset in presets.PRESETS.items()
        for part in preset.slide.split(";")
        for cited in expand(part.strip())
        if cited not in entries
    }
    assert not missing, missing


def test_every_lecture_id_cited_anywhere_is_in_the_lecture():
    """The code's comments, the models' sources and every doc cite the lecture by id (S7, T4, S16a, F3)."""
    entries = lecture_entries()
    cited = {(m, path.name) for path in text_files() for m in CITED.findall(path.read_text(encoding="utf-8"))}
    cited |= {(c, m.name) for m in reflection.MODELS.values() for c in CITED.findall(m.source)}
    missing = sorted(f"{c} ({where})" for c, where in cited if c not in entries)
    assert not missing, missing
