"""The set-up `make run` and `make test` do: the lock (constraints.txt) and Debian's packages.

The lock is checked offline against the installed distributions' own metadata; scripts/debian-package
(what `make test` runs for Debian's chromium) runs for real, with `id`, `sudo` and `apt-get` replaced by
small scripts on PATH that play a root user, a user with passwordless sudo and one without.
"""

from __future__ import annotations

import os
import re
import stat
import subprocess
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "constraints.txt"
SCRIPT = ROOT / "scripts" / "debian-package"


def locked() -> dict[str, str]:
    """{canonical name: version} pinned by constraints.txt."""
    pins: dict[str, str] = {}
    for line in LOCK.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, sep, version = line.partition("==")
            assert sep and version, f"constraints.txt: {line!r} is not NAME==VERSION"
            pins[canonicalize_name(name)] = version
    return pins


def project_requirements() -> list[Requirement]:
    """The dependencies of pyproject.toml and of every extra."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    lines = list(project["dependencies"])
    for extra in project.get("optional-dependencies", {}).values():
        lines.extend(extra)
    return [Requirement(line) for line in lines]


def closure(requirements: list[Requirement]) -> dict[str, list[Requirement]]:
    """Every distribution the requirements pull in (markers evaluated here), with what asks for it."""
    wanted: dict[str, list[Requirement]] = {}
    todo = [(r, "") for r in requirements]
    seen: set[tuple[str, str]] = set()
    while todo:
        req, extra = todo.pop()
        if req.marker is not None and not req.marker.evaluate({"extra": extra}):
            continue
        name = canonicalize_name(req.name)
        wanted.setdefault(name, []).append(req)
        for want in ["", *sorted(req.extras)]:
            if (name, want) in seen:
                continue
            seen.add((name, want))
            try:
                dist = metadata.distribution(req.name)
            except metadata.PackageNotFoundError:
                continue  # reported by the callers: the distribution is not installed
            todo.extend((Requirement(r), want) for r in dist.requires or [])
    return wanted


def test_lock_pins_everything_the_project_installs() -> None:
    """Every distribution pyproject.toml pulls in (all extras) is pinned, at a version its requirers allow.

    This is what makes `pip install -c constraints.txt` install exactly the locked set; a dependency added
    to pyproject.toml without `make lock` fails here.
    """
    pins = locked()
    wanted = closure(project_requirements())
    missing = sorted(name for name in wanted if name not in pins)
    assert not missing, f"not in constraints.txt (run `make lock`): {missing}"
    refused = [
        f"{name}=={pins[name]} against {req}"
        for name, reqs in wanted.items()
        for req in reqs
        if not req.specifier.contains(pins[name], prereleases=True)
    ]
    assert not refused, refused


def test_this_environment_was_installed_from_the_lock() -> None:
    """The venv running the tests holds the locked version of every distribution the project needs."""
    pins = locked()
    wanted = closure(project_requirements())
    assert len(wanted) > 50  # the project's dependency tree, not an empty walk
    different = {
        name: (metadata.version(name), pins[name])
        for name in wanted
        if name in pins and Version(metadata.version(name)) != Version(pins[name])
    }
    assert not different, f"installed vs locked (`make test` reinstalls from the lock): {different}"


def test_the_runtime_install_is_a_subset_of_the_lock() -> None:
    """The Dockerfile installs only the runtime dependencies with -c constraints.txt: all are pinned."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    runtime = closure([Requirement(r) for r in project["dependencies"]])
    assert {"numpy", "scipy", "casadi", "fastapi", "uvicorn"} <= set(runtime)
    assert set(runtime) <= set(locked())


def make_dry_run(*args: str) -> list[str]:
    """The commands `make -n ARGS` would run, one per line."""
    run = subprocess.run(["make", "-n", *args], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stdout + run.stderr
    return run.stdout.splitlines()


def test_make_installs_from_the_lock_and_reinstalls_when_it_changes() -> None:
    """With constraints.txt newer than the install stamps, `make` reinstalls both, always with -c."""
    lines = make_dry_run("-W", "constraints.txt", ".venv/.installed-run", ".venv/.installed-dev")
    installs = [line for line in lines if "pip install" in line]
    assert any(line.endswith("-e .") for line in installs), lines
    assert any(line.endswith("-e '.[dev]'") for line in installs), lines
    assert all("-c constraints.txt" in line for line in installs), installs


def test_make_test_gets_chromium_first_and_ci_is_make_test() -> None:
    """`make test` checks for chromium before it installs anything; .ci/run only calls `make test`."""
    lines = make_dry_run("-W", "constraints.txt", "test")
    first_install = next(i for i, line in enumerate(lines) if "pip install" in line)
    chromium = next(i for i, line in enumerate(lines) if "debian-package chromium" in line)
    assert chromium < first_install
    commands = [
        line
        for line in (ROOT / ".ci" / "run").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    assert commands[-1] == "exec make test"
    assert not any(re.search(r"\b(apt-get|pip|python3?)\b", line) for line in commands), commands


def fake_system(tmp_path: Path, uid: int, sudo: bool, installs: bool = True) -> tuple[dict[str, str], Path]:
    """PATH with stand-ins for id, sudo and apt-get; apt-get logs its calls and "installs" the file."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    log = tmp_path / "calls.log"
    target = tmp_path / "usr-bin-chromium"
    scripts = {
        "id": f'#!/bin/sh\n[ "$1" = -u ] && echo {uid} && exit 0\nexit 1\n',
        "apt-get": (
            f'#!/bin/sh\necho "apt-get $* DEBIAN_FRONTEND=$DEBIAN_FRONTEND" >> {log}\n'
            + (f'[ "$1" = install ] && touch {target} && chmod +x {target}\n' if installs else "")
            + "exit 0\n"
        ),
    }
    if sudo:
        scripts["sudo"] = f'#!/bin/sh\necho "sudo $*" >> {log}\n[ "$1" = -n ] && shift\nexec "$@"\n'
    else:  # sudo that wants a password
        scripts["sudo"] = '#!/bin/sh\necho "sudo: a password is required" >&2\nexit 1\n'
    for name, text in scripts.items():
        path = bin_dir / name
        path.write_text(text)
        path.chmod(path.stat().st_mode | stat.S_IXUSR)
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}/usr/bin{os.pathsep}/bin"}
    return env, target


def ensure(env: dict[str, str], target: Path) -> subprocess.CompletedProcess[str]:
    """scripts/debian-package chromium test -x TARGET, as the Makefile's chromium target runs it."""
    return subprocess.run(
        ["sh", str(SCRIPT), "chromium", "test", "-x", str(target)],
        env=env,
        capture_output=True,
        text=True,
        timeout=30,
    )


def calls(tmp_path: Path) -> list[str]:
    log = tmp_path / "calls.log"
    return log.read_text().splitlines() if log.exists() else []


def test_a_user_who_may_not_install_gets_the_exact_command_at_once(tmp_path: Path) -> None:
    """No root, no passwordless sudo, no chromium: `make chromium` stops with the command to run."""
    env, target = fake_system(tmp_path, uid=1000, sudo=False)
    run = subprocess.run(
        ["make", "-s", "chromium", f"CHROMIUM={target}"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert run.returncode != 0
    assert "    sudo apt-get update && sudo apt-get install -y chromium\n" in run.stderr
    assert calls(tmp_path) == []
    assert not target.exists()


@pytest.mark.parametrize(("uid", "sudo", "prefix"), [(0, False, ""), (1000, True, "sudo -n env ")])
def test_a_user_who_may_install_gets_chromium_installed(
    tmp_path: Path, uid: int, sudo: bool, prefix: str
) -> None:
    """Root runs apt-get itself; a user with passwordless sudo through `sudo -n`. Update, then install."""
    env, target = fake_system(tmp_path, uid=uid, sudo=sudo)
    run = ensure(env, target)
    assert run.returncode == 0, run.stderr
    assert target.exists()
    apt = [line for line in calls(tmp_path) if line.startswith("apt-get")]
    assert apt == [
        "apt-get update -qq DEBIAN_FRONTEND=noninteractive",
        "apt-get install -y -qq chromium DEBIAN_FRONTEND=noninteractive",
    ]
    sudo_calls = [line for line in calls(tmp_path) if line.startswith("sudo")]
    if sudo:
        assert sudo_calls[0] == "sudo -n true"
        assert all(line.startswith(prefix) for line in sudo_calls[1:]) and len(sudo_calls) == 3
    else:
        assert sudo_calls == []


def test_nothing_happens_when_chromium_is_there(tmp_path: Path) -> None:
    """An installed chromium is left alone: no sudo, no apt-get."""
    env, target = fake_system(tmp_path, uid=0, sudo=True)
    target.write_text("#!/bin/sh\n")
    target.chmod(0o755)
    run = ensure(env, target)
    assert (run.returncode, run.stderr, calls(tmp_path)) == (0, "", [])


def test_an_install_that_does_not_provide_the_file_fails(tmp_path: Path) -> None:
    """If apt-get succeeds but the check still fails, the script says so and fails."""
    env, target = fake_system(tmp_path, uid=0, sudo=False, installs=False)
    run = ensure(env, target)
    assert run.returncode == 1
    assert re.search(r"still fails after installing chromium", run.stderr)
