"""Generated docs match the code they are generated from."""

from tools import gendocs


def test_generated_docs_are_fresh():
  assert gendocs.main(["--check"]) == 0, "run: python -m tools.gendocs"


def test_every_config_key_is_documented():
  text = gendocs.config_md()
  for row in (ln for ln in text.splitlines() if ln.startswith("| `")):
    assert not row.rstrip().endswith("|  |"), row
