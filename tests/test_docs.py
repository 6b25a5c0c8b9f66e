"""The documentation points at real things: docs/method.md has every fact the code cites, its reference
values are the code's, and every file the README names exists."""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import pytest

from solver import System
from solver.bounds import base_rotation_bounds
from tests.paper_cases import CASES

ROOT = Path(__file__).resolve().parents[1]
METHOD = ROOT / "docs" / "method.md"
README = ROOT / "README.md"
#: Where the code cites the method (the packages, their tests, benchmarks; atlas/ once it exists).
CITING = ("solver", "app", "schemas", "figures", "tests", "bench", "atlas")
#: "method.md fact 3", "docs/method.md fact 3", "method.md facts 7 and 4", "method.md facts 1, 2 and 5".
CITATION = re.compile(r"method\.md,? facts? (\d+(?:(?:, | and )\d+)*)")
FACT_HEADING = re.compile(r"^### Fact (\d+)\. ", re.MULTILINE)
#: File names the README may mention without a folder.
MEDIA_TYPE = re.compile(r"(application|text|image)/")
FILE_SUFFIXES = (".py", ".md", ".toml", ".txt", ".json", ".jsonl", ".png", ".svg", ".cfg", ".yml", ".yaml")


def method_text() -> str:
    return METHOD.read_text(encoding="utf-8")


def facts() -> list[int]:
    """The fact numbers of docs/method.md, in order."""
    return [int(n) for n in FACT_HEADING.findall(method_text())]


def citations() -> dict[int, list[str]]:
    """{fact number: ["path:line", ...]} for every citation of a method.md fact in the code and tests."""
    found: dict[int, list[str]] = {}
    for folder in CITING:
        for path in sorted((ROOT / folder).rglob("*.py")) if (ROOT / folder).is_dir() else []:
            for lineno, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                for match in CITATION.finditer(line):
                    for number in re.findall(r"\d+", match.group(1)):
                        found.setdefault(int(number), []).append(f"{path.relative_to(ROOT)}:{lineno}")
    return found


def test_facts_are_numbered_one_to_n() -> None:
    """Facts 1..N, each once, in order (the code cites them by number)."""
    numbers = facts()
    assert numbers == list(range(1, len(numbers) + 1))
    assert len(numbers) >= 8


def test_the_citation_pattern_reads_every_form() -> None:
    """The forms the code uses: one fact, several facts, with or without docs/."""
    text = "docs/method.md fact 3; method.md facts 7 and 4; (method.md, facts 1, 2 and 5)"
    numbers = [n for m in CITATION.finditer(text) for n in re.findall(r"\d+", m.group(1))]
    assert numbers == ["3", "7", "4", "1", "2", "5"]


def test_every_cited_fact_exists() -> None:
    """Every "method.md fact N" in solver/, app/, schemas/, figures/, tests/, bench/ names a fact of
    docs/method.md."""
    cited = citations()
    assert len(cited) >= 5  # the code does cite the facts: the scan found them
    missing = {n: where for n, where in cited.items() if n not in facts()}
    assert not missing, f"cited but not in docs/method.md: {missing}"


def test_every_citation_points_into_docs() -> None:
    """Citations name the file in the repository: "docs/method.md", never a bare "method.md"."""
    bare = []
    for folder in CITING:
        for path in sorted((ROOT / folder).rglob("*.py")) if (ROOT / folder).is_dir() else []:
            if path == Path(__file__).resolve():
                continue
            for lineno, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                if re.search(r"(?<![/\w])method\.md", line):
                    bare.append(f"{path.relative_to(ROOT)}:{lineno}")
    assert not bare, f"bare method.md citations: {bare}"


def readme_paths() -> list[str]:
    """Relative link targets and the file paths in inline code of README.md."""
    text = README.read_text(encoding="utf-8")
    links = [t for t in re.findall(r"\]\(([^)\s]+)\)", text) if not re.match(r"[a-z]+:|#", t)]
    code = re.findall(r"`([^`\s]+)`", text)
    paths = [
        c
        for c in code
        if "/" in c and not c.startswith("/") and not re.search(r"[?:|…]", c) and not MEDIA_TYPE.match(c)
    ]
    names = [
        c for c in code if "/" not in c and (c.endswith(FILE_SUFFIXES) or c in ("Dockerfile", "Makefile"))
    ]
    return links + paths + names


def test_readme_paths_exist() -> None:
    """Every relative link, image and file path the README names is in the repository (outputs that
    .gitignore lists, such as bench/results/, excepted)."""
    ignored = {line.strip() for line in (ROOT / ".gitignore").read_text().splitlines() if line.strip()}
    paths = readme_paths()
    assert {"docs/method.md", "docs/page.png", "docs/example-a-snapshots.png", "constraints.txt"} <= set(
        paths
    )
    names = set()
    for _folder, dirs, files in os.walk(ROOT):
        dirs[:] = [
            d for d in dirs if not d.startswith(".") and d != "__pycache__" and not d.endswith("-info")
        ]
        names.update(files)
    missing = []
    for item in paths:
        if item in ignored:
            continue
        if "/" in item:
            if not (ROOT / item).exists():
                missing.append(item)
        elif item not in names:
            missing.append(item)
    assert not missing, missing


def deg(value: float, digits: int) -> str:
    """``value`` [rad] in degrees as docs/method.md writes it (Unicode minus)."""
    return f"{math.degrees(value):.{digits}f}°".replace("-", "−")


def num(value: float, digits: int) -> str:
    return f"{value:.{digits}f}".replace("-", "−")


def table_row(label: str) -> str:
    """The first Markdown table row of docs/method.md whose first cell is ``label``."""
    for line in method_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells[0] == label:
            return line
    raise AssertionError(f"no row {label!r} in docs/method.md")


def test_table1_values_are_the_codes() -> None:
    """The α's, a, b, c, radii, f1, f2 and fact 7's rate in docs/method.md are what solver computes."""
    k = System.table1().coefficients
    alphas = ", ".join(num(a, 4 if i else 2) for i, a in enumerate((k.alpha0, k.alpha1, k.alpha2, k.alpha3)))
    assert alphas in table_row("α0, α1, α2, α3 [kg m²]")
    assert f"0, {num(k.b, 4)}, {num(k.c, 4)}" in table_row("a, b, c [m]")
    assert f"{num(k.r_max, 4)}, {num(k.r_min, 4)}" in table_row("R_max, R_min [m]")
    assert f"{num(k.f1(1.0), 4)}, {num(k.f1(-1.0), 4)}" in table_row("f1(1), f1(−1)")
    assert f"{num(k.f2(1.0), 4)}, {num(k.f2(-1.0), 4)}" in table_row("f2(1), f2(−1)")
    rate = 4.0 * k.alpha3 / k.alpha0
    assert num(rate, 4) in table_row("4 α3/α0 (fact 7)")
    fact7 = " ".join(method_text().split("### Fact 7.", 1)[1].split("### Fact 8.", 1)[0].split())
    assert f"{num(rate, 3)} per radian" in fact7
    assert f"{math.degrees(rate * math.pi / 2):.1f}° for a 90° sweep" in fact7


@pytest.mark.parametrize("case", ["A", "B", "C"])
def test_example_bounds_are_the_codes(case: str) -> None:
    """Each example's computed paper bounds and tight bounds in docs/method.md are solver's."""
    start, goal = CASES[case]
    bounds = base_rotation_bounds(System.table1(), start, goal)
    row = table_row(case)
    assert f"/ ({deg(bounds.paper.lo, 2)}, {deg(bounds.paper.hi, 2)})" in row
    assert f"({deg(bounds.tight.lo, 2)}, {deg(bounds.tight.hi, 2)})" in row
    assert f"({deg(bounds.delta_theta1, 0)}, {deg(bounds.delta_q2, 0)})" in row
