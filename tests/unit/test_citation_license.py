"""CITATION.cff and LICENSE agree with pyproject.toml (no YAML parser: the file's top-level keys
are read line by line, which is all a drift check needs)."""
from __future__ import annotations

import re

from _paths import ROOT, tomllib

import jbopt._version


def _top_level(text: str) -> dict:
    """``key: value`` lines of a CFF file that start in column 0 (values unquoted)."""
    out = {}
    for line in text.splitlines():
        m = re.match(r'^([A-Za-z][\w-]*):\s*(.*)$', line)
        if m:
            out[m.group(1)] = m.group(2).strip().strip('"')
    return out


def test_citation_matches_the_package():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    text = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    keys = _top_level(text)
    assert keys["cff-version"] == "1.2.0"
    assert {"message", "title", "authors", "references", "type"} <= set(keys)
    # the version is written once, in jbopt/_version.py (pyproject reads it from there)
    assert project["dynamic"] == ["version"]
    assert keys["version"] == jbopt._version.__version__  # a release bumps both
    assert keys["license"] == project["license"]["text"]
    # the study the physics follows (README, docs/laws.md), cited under references
    assert "10.1016/j.triboint.2018.06.031" in text.split("references:", 1)[1]
    assert "Starting and stopping behavior of worn journal bearings" in text


def test_license_is_the_declared_one():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("BSD 3-Clause License")
    assert "the jbopt developers" in text.splitlines()[2]
