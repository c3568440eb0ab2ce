"""README.md carries the case-file reference generated from the schema; keep them equal."""
from pmps.case import reference

from helpers import ROOT


def test_readme_case_reference_is_current():
    text = (ROOT / "README.md").read_text()
    start, end = text.index("<!-- keys -->\n") + len("<!-- keys -->\n"), text.index("<!-- /keys -->")
    assert text[start:end] == reference(), "README.md's case reference is stale: regenerate with python -m pmps keys"


def test_readme_names_the_two_commands():
    text = (ROOT / "README.md").read_text()
    assert "launch/run" in text and "launch/test" in text
    ci = (ROOT / ".ci" / "run").read_text()
    assert "launch/test" in ci
