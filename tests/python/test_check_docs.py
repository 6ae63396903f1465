"""scripts/check-docs.py runs a Markdown file's shell and Python blocks and
fails for what a reader would trip on: a failing block, an output that
differs from the one quoted, a block left unrun without a reason."""
import subprocess
import sys

from conftest import BINARY_DIR, SOURCE_DIR

SCRIPT = SOURCE_DIR / "scripts" / "check-docs.py"


def check(tmp_path, text):
    md = tmp_path / "doc.md"
    md.write_text(text)
    p = subprocess.run([sys.executable, str(SCRIPT), "--build", str(BINARY_DIR), str(md)], capture_output=True,
                       text=True, timeout=120)
    return p.returncode, p.stdout


GOOD = """Text.

<!-- file: data.txt -->
```
three
```

```sh
echo one; cat data.txt
```

<!-- output of the block above -->
```text
one
three
```

```python
import invjac
print(len(invjac.FrameSource("datasets/very-fast")))
```

<!-- output of the block above -->
```text
100
```

<!-- not run: it would take hours -->
```sh
exit 1
```
"""


def test_a_document_whose_blocks_run_passes(tmp_path):
    code, out = check(tmp_path, GOOD)
    assert code == 0, out
    assert "check-docs: 2 ran, 2 output ok, 1 file, 1 not run, 0 FAIL" in out
    assert "it would take hours" in out  # the reason is reported


def test_a_failing_block_fails(tmp_path):
    code, out = check(tmp_path, GOOD.replace("echo one; cat data.txt", "echo one; false"))
    assert code == 1 and "exit status 1" in out, out


def test_another_output_than_the_quoted_one_fails(tmp_path):
    code, out = check(tmp_path, GOOD.replace("100\n```", "99\n```"))
    assert code == 1 and "expected '99', got '100'" in out, out


def test_any_lines_are_skipped_only_where_the_text_says_so(tmp_path):
    assert check(tmp_path, GOOD.replace("```text\nthree\n```", "```text\nthree\n```"))[0] == 0
    code, out = check(tmp_path, GOOD.replace("```text\none\nthree", "```text\nthree"))
    assert code == 1, out
    assert check(tmp_path, GOOD.replace("```text\none\nthree", "```text\n…\nthree"))[0] == 0


def test_not_run_needs_a_reason_and_markers_are_known(tmp_path):
    code, out = check(tmp_path, GOOD.replace("not run: it would take hours", "not run:"))
    assert code == 1 and "without a reason" in out, out
    (tmp_path / "doc.md").write_text(GOOD.replace("<!-- not run: it would take hours -->", "<!-- skip -->"))
    p = subprocess.run([sys.executable, str(SCRIPT), "--build", str(BINARY_DIR), str(tmp_path / "doc.md")],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "unknown marker" in p.stderr, p.stderr
