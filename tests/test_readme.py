"""Every Python snippet of README.md runs (a README snippet that is not run is not true for long).

Oracle: the snippet's own output, and the facts it states (a PI loop reaches its set-point).
"""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_snippets_run(capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README has no python snippet"
    for code in blocks:
        namespace = {}
        exec(compile(code, str(README), "exec"), namespace)
    traj = namespace["traj"]
    assert abs(traj["speed"][-1] - 1.5) < 1e-2
    assert namespace["sweep"]["speed"].shape[0] == 4


def test_readme_shows_the_two_commands_first():
    text = README.read_text()
    first = text.index("```sh")
    block = text[first:text.index("```", first + 5)]
    assert "make demo" in block and "make test" in block
