"""The docs stay true to the code: docs/cases.md carries the case-file reference generated
from the schema (launch/update-docs), and the README names the two commands CI runs."""
from pmps.case import reference

from helpers import ROOT


def test_case_reference_is_current():
    text = (ROOT / "docs" / "cases.md").read_text()
    start, end = text.index("<!-- keys -->\n") + len("<!-- keys -->\n"), text.index("<!-- /keys -->")
    assert text[start:end] == reference(), \
        "docs/cases.md's case reference is stale: regenerate it with launch/update-docs"


def test_readme_names_the_two_commands():
    text = (ROOT / "README.md").read_text()
    assert "launch/run" in text and "launch/test" in text
    ci = (ROOT / ".ci" / "run").read_text()
    assert "launch/test" in ci
