"""The README's Python example runs and prints what its comments say."""

import contextlib
import io
import os
import re

from conftest import ROOT


def test_readme_python_example_prints_its_comments():
    text = (ROOT / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    # A print's output is its trailing comment, or the comment line after it.
    lines = code.splitlines()
    expected = []
    for k, line in enumerate(lines):
        if line.startswith("print("):
            comment = line.split("# ", 1)[1] if "# " in line else lines[k + 1].lstrip("# ")
            expected.append(comment.strip())
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(code, "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    printed = [line.strip() for line in out.getvalue().splitlines()]
    assert printed == expected
