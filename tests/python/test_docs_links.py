"""Every relative link in README.md and docs/**/*.md points to an existing file or directory,
and a link's #fragment names a heading of its target (GitHub's anchors)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
# [text](target) and ![alt](target); the target ends at the first space or ')'.
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
FENCE = re.compile(r"^(```|~~~).*?^\1", re.M | re.S)
HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$", re.M)


def markdown_files():
    return [REPO / "README.md"] + sorted((REPO / "docs").rglob("*.md"))


def anchor(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to '-'."""
    text = re.sub(r"[`*]|\[([^\]]*)\]\([^)]*\)", r"\1", heading).strip().lower()
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def anchors(path: Path) -> set:
    text = FENCE.sub("", path.read_text())
    return {anchor(h) for h in HEADING.findall(text)}


def broken_links(path: Path) -> list:
    """'TARGET: reason' for every relative link of `path` that does not resolve."""
    bad = []
    for target in LINK.findall(FENCE.sub("", path.read_text())):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
            continue
        file_part, _, fragment = target.partition("#")
        dest = (path.parent / file_part).resolve() if file_part else path
        if not dest.exists():
            bad.append(f"{target}: no such file")
        elif fragment and dest.is_file() and dest.suffix == ".md":
            if fragment not in anchors(dest):
                bad.append(f"{target}: no heading '#{fragment}' in {dest.name}")
    return bad


def test_the_scan_finds_the_documents_and_their_links():
    names = {p.relative_to(REPO).as_posix() for p in markdown_files()}
    assert {"README.md", "docs/design.md", "docs/outputs.md"} <= names
    assert len(LINK.findall((REPO / "README.md").read_text())) >= 5


@pytest.mark.parametrize("path", markdown_files(), ids=lambda p: str(p.relative_to(REPO)))
def test_every_relative_link_resolves(path):
    bad = broken_links(path)
    assert not bad, f"{path.relative_to(REPO)}: broken links: {bad}"


def test_a_broken_link_would_be_caught(tmp_path):
    (tmp_path / "other.md").write_text("# Other file\n\n## Lockstep vs realtime\n")
    doc = tmp_path / "doc.md"
    doc.write_text(
        "# Title\n\n[ok](other.md) [ok](other.md#lockstep-vs-realtime) [ok](#title)\n"
        "[web](https://example.org/x) ![img](missing.png) [gone](nowhere/file.md)\n"
        "[bad anchor](other.md#no-such-heading)\n\n```\n[in code](not/checked.md)\n```\n"
    )
    assert broken_links(doc) == [
        "missing.png: no such file",
        "nowhere/file.md: no such file",
        "other.md#no-such-heading: no heading '#no-such-heading' in other.md",
    ]


def test_anchor_follows_github():
    assert anchor("Plant parameters (`lpv_tracker_plant`)") == "plant-parameters-lpv_tracker_plant"
    assert anchor("`lpv-synth`: designing a gain") == "lpv-synth-designing-a-gain"
    assert anchor("12. Calibrating the pitch filter") == "12-calibrating-the-pitch-filter"
