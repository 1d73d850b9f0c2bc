"""Every command the README and the docs show runs, so that a renamed flag breaks the build and
not the reader.

Each page's fenced `sh`, `bash` and `python` blocks run in order in one fresh folder, as a
reader following the page would run them: `hevesim` is the binary under test, `python` the
suite's own (with the hevesim package and fmpy), `target/`, `data/` and `docs/` the
repository's. A block too long or too dependent to run here says so on the line before its
fence, `<!-- not run: why -->`, and names where the same thing is tested.
"""

import os
import pathlib
import re
import subprocess
import sys

import pytest

from conftest import FMU_DIR, HEVESIM, ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
RUNNABLE = {"sh": "bash", "bash": "bash", "python": "python"}
NOT_RUN = re.compile(r"^<!-- not run: (.+) -->$")


def blocks(text):
    """The page's command blocks: (line, language, code, why it is not run or None)."""
    found, lines = [], text.splitlines()
    k = 0
    while k < len(lines):
        fence = re.fullmatch(r"```(\w+)", lines[k])
        if not fence:
            k += 1
            continue
        end = lines.index("```", k + 1)
        marker = NOT_RUN.match(lines[k - 1]) if k > 0 else None
        found.append((k + 1, fence.group(1), "\n".join(lines[k + 1:end]), marker and marker.group(1)))
        k = end + 1
    return [b for b in found if b[1] in RUNNABLE]


def page_id(page):
    return str(page.relative_to(ROOT))


@pytest.fixture
def reader(tmp_path):
    """A fresh folder with the repository's target/, data/ and docs/, and a PATH whose
    `hevesim` and `python` are the ones under test."""
    bin_dir = tmp_path / ".bin"
    bin_dir.mkdir()
    for name, target in (("hevesim", HEVESIM), ("python", pathlib.Path(sys.executable))):
        (bin_dir / name).symlink_to(target)
    work = tmp_path / "work"
    work.mkdir()
    for name in ("target", "data", "docs"):
        (work / name).symlink_to(ROOT / name)
    env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}", HEVESIM_FMU_DIR=str(FMU_DIR))
    return work, env


@pytest.mark.parametrize("page", [p for p in PAGES if any(not why for *_, why in blocks(p.read_text()))], ids=page_id)
def test_every_command_a_page_shows_runs(page, reader):
    work, env = reader
    for line, language, code, why in blocks(page.read_text()):
        if why:
            continue
        if RUNNABLE[language] == "bash":
            command = ["bash", "-euo", "pipefail", "-c", code]
        else:
            command = [sys.executable, "-c", code]
        out = subprocess.run(command, cwd=work, env=env, capture_output=True, text=True, timeout=600)
        assert out.returncode == 0, f"{page_id(page)}:{line} ({language}) failed:\n{code}\n{out.stdout[-2000:]}{out.stderr[-2000:]}"


def test_the_pages_run_their_commands_and_say_why_not_where_they_do_not():
    # The README's commands are the two set-up commands a newcomer copies, and neither runs here
    # (the suite is the second); the book's pages run most of theirs.
    readme = blocks((ROOT / "README.md").read_text())
    assert [(code, bool(why)) for _, _, code, why in readme] == [("cargo xtask table1", True), ("tests/run", True)]
    book = [b for page in PAGES[1:] for b in blocks(page.read_text())]
    assert sum(1 for *_, why in book if not why) >= 10, "the book runs too few of its commands"
    for page in PAGES:
        for line, _, _, why in blocks(page.read_text()):
            assert why is None or len(why) > 10, f"{page_id(page)}:{line}: say why the block does not run"


def test_the_extractor_finds_fences_and_their_markers():
    text = "intro\n\n```sh\nhevesim params\n```\n\n<!-- not run: too long for CI -->\n```python\nimport x\n```\n```toml\na = 1\n```\n"
    assert blocks(text) == [(3, "sh", "hevesim params", None), (8, "python", "import x", "too long for CI")]


def slug(heading):
    """A heading's anchor as GitHub makes it."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower().replace("`", ""))
    return text.replace(" ", "-")


def test_every_link_of_the_book_reaches_its_file_and_heading():
    broken = []
    for page in PAGES:
        text = re.sub(r"```.*?```", "", page.read_text(), flags=re.S)
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"https?:", target):
                continue
            path, _, anchor = target.partition("#")
            file = (page.parent / path).resolve() if path else page
            if not file.exists():
                broken.append(f"{page_id(page)}: {target} (no such file)")
            elif anchor and file.suffix == ".md":
                headings = re.findall(r"^#+ (.+)$", file.read_text(), flags=re.M)
                if anchor not in {slug(h) for h in headings}:
                    broken.append(f"{page_id(page)}: {target} (no such heading)")
    assert not broken, "\n".join(broken)
