"""Every Python example in README.md and docs/**/*.md runs: one test per page.

A page's ```python blocks run in order in one namespace (a later block may use what an
earlier one made), in a fresh temporary folder, so an example writes nothing into the
checkout. Blocks of other languages are marked as such (```sh, ```toml, ```text,
```console) and are not run; an unmarked block fails the test, so that no example hides from
it by accident.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import matplotlib
import pytest

ROOT = Path(__file__).resolve().parents[1]

#: The pages whose examples run: the README and every Markdown page of the site's source.
PAGES = sorted(
    [ROOT / "README.md", *(p for p in (ROOT / "docs").rglob("*.md") if "generated" not in p.parts)]
)

#: A fenced block: its fence, its info string (the language) and its body.
FENCE = re.compile(
    r"^(?P<fence>```+|~~~+)(?P<info>[^\n`]*)\n(?P<body>.*?)^(?P=fence)[ \t]*$", re.M | re.S
)


def blocks(text: str) -> list[tuple[str, int, str]]:
    """The fenced blocks of ``text``: (language, line of the fence, code)."""
    found = []
    for match in FENCE.finditer(text):
        language = match["info"].strip().split(" ")[0].strip("{}") if match["info"].strip() else ""
        found.append((language, text.count("\n", 0, match.start()) + 1, match["body"]))
    return found


def test_the_fence_pattern_finds_marked_and_unmarked_blocks() -> None:
    text = "a\n```python\nx = 1\n```\n\n```\nplain\n```\n```{math}\nx\n```\n"
    assert blocks(text) == [("python", 2, "x = 1\n"), ("", 6, "plain\n"), ("math", 9, "x\n")]


def test_every_page_is_found() -> None:
    names = {p.relative_to(ROOT).as_posix() for p in PAGES}
    assert "README.md" in names
    assert "docs/tutorials/getting-started.md" in names


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_examples_run(page: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    found = blocks(page.read_text(encoding="utf-8"))
    unmarked = [line for language, line, _ in found if not language]
    assert not unmarked, f"{page.name}: blocks without a language at lines {unmarked}"
    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict[str, object] = {"__name__": f"example:{page.name}"}
    for language, line, code in found:
        if language != "python":
            continue
        compiled = compile("\n" * line + code, f"{page.relative_to(ROOT)}", "exec")
        exec(compiled, namespace)
    assert os.getcwd() == str(tmp_path)
