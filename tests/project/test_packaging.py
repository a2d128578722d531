"""The release files: the sdist holds the sources, the wheel its fused step, and it installs.

The sdist and the wheel are built as ``make wheel`` builds them, but offline: ``python -m build
--no-isolation`` (setuptools, numpy and build from the dev dependencies) from a copy of the
checkout's files, so the checkout gets no ``build/`` or ``*.egg-info``; the wheel is built from
the sdist, which so proves it complete. ``auditwheel repair`` then gives the wheel its manylinux
tag. The wheel is installed into a fresh virtual environment, with its dependencies from the
package index (``--only-binary :all:``: nothing is compiled there), and run from a folder
outside the checkout. Without the package index that install fails, and so does the test.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tarfile
import tomllib
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import NamedTuple

import pinocchio
import pytest

ROOT = Path(__file__).resolve().parents[2]
VERSION = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
#: The libraries the fused step links that the pin wheel provides (the Makefile's FUSED_LIBS).
FUSED_LIBRARIES = (
    "libpinocchio_default.so",
    "libpinocchio_collision.so",
    "libcoal.so",
    "libboost_python*",
)


class Dists(NamedTuple):
    """The release files built from one copy of the checkout."""

    sdist: Path
    wheel: Path  # after auditwheel repair: the file `make wheel` leaves in dist/


def _checkout_files() -> list[str]:
    """Paths (relative to the checkout) of the project's files: git's list, or the tree.

    git's list is every file it tracks or would track (not ignored), so a new module is
    packaged before it is committed, and nothing ignored (``*.so``, ``build/``) is.
    """
    try:
        listing = subprocess.run(
            ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
            cwd=ROOT,
            capture_output=True,
            check=True,
        ).stdout.decode()
        files = [f for f in listing.split("\0") if f]
    except (OSError, subprocess.CalledProcessError):  # not a git checkout (an sdist)
        files = [
            str(p.relative_to(ROOT))
            for p in ROOT.rglob("*")
            if p.is_file()
            and not {".venv", ".git", "__pycache__", "build", "dist", "out"} & set(p.parts)
            and p.suffix != ".so"
        ]
    return sorted({f for f in files if (ROOT / f).is_file()})


def _package_data_files() -> list[str]:
    """Every file under ``toolkit/`` that is not Python source: what the wheel must hold."""
    return [f for f in _checkout_files() if f.startswith("toolkit/") and not f.endswith(".py")]


def _run(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Run a command to completion, its output captured (a timeout only against a hang)."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "TOOLKIT_REFERENCE_PATH")
    }
    return subprocess.run(
        [str(a) for a in args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=1200,
        check=False,
    )


@pytest.fixture(scope="module")
def dists(tmp_path_factory: pytest.TempPathFactory) -> Dists:
    """The sdist and the repaired wheel, built from a copy of the checkout's files."""
    source = tmp_path_factory.mktemp("source")
    for name in _checkout_files():
        target = source / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, target)
    built = tmp_path_factory.mktemp("built")
    build = _run(sys.executable, "-m", "build", "--no-isolation", "--outdir", built, source)
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    (sdist,) = built.glob("planar_priority_toolkit-*.tar.gz")
    (linux_wheel,) = built.glob("planar_priority_toolkit-*.whl")
    release = tmp_path_factory.mktemp("dist")
    auditwheel = Path(sys.executable).parent / "auditwheel"  # patchelf is beside it
    # as `make wheel` repairs it: the fused step's Pinocchio, coal and boost.python come from
    # the pin wheel at run time (found here in the build's pin), never grafted
    pin_lib = Path(pinocchio.__file__).parents[3]
    excluded = [f"--exclude={name}" for name in FUSED_LIBRARIES]
    repair = subprocess.run(
        [
            str(auditwheel),
            "repair",
            f"--ldpaths={pin_lib}",
            *excluded,
            "--wheel-dir",
            str(release),
            str(linux_wheel),
        ],
        env={**os.environ, "PATH": f"{auditwheel.parent}{os.pathsep}{os.environ['PATH']}"},
        capture_output=True,
        text=True,
        check=False,
    )
    assert repair.returncode == 0, repair.stderr
    (wheel,) = release.glob("planar_priority_toolkit-*.whl")
    return Dists(sdist, wheel)


def test_data_files_are_found() -> None:
    data = _package_data_files()
    # The list is derived, not written by hand; it must at least hold what `list` reads.
    assert "toolkit/py.typed" in data
    assert "toolkit/compiled/fused_step.cpp" in data
    assert sum(f.startswith("toolkit/scenarios/data/") and f.endswith(".toml") for f in data) >= 18


def test_sdist_holds_what_the_build_needs(dists: Dists) -> None:
    assert dists.sdist.name == f"planar_priority_toolkit-{VERSION}.tar.gz"
    top = f"planar_priority_toolkit-{VERSION}/"
    with tarfile.open(dists.sdist) as archive:
        names = {n.removeprefix(top) for n in archive.getnames()}
    for name in ("pyproject.toml", "setup.py", "README.md", "LICENSE", "PKG-INFO"):
        assert name in names
    assert "toolkit/compiled/fused_step.cpp" in names  # the fused step's C++ source
    package = [f for f in _checkout_files() if f.startswith("toolkit/")]
    assert [f for f in package if f not in names] == []
    assert not any(n.endswith(".so") for n in names)  # sources only, nothing built


def test_wheel_holds_the_fused_step_and_every_data_file(dists: Dists) -> None:
    # auditwheel grafted no library: Pinocchio, coal and boost.python are the pin wheel's
    assert dists.wheel.name.startswith(f"planar_priority_toolkit-{VERSION}-cp311-cp311-manylinux")
    with zipfile.ZipFile(dists.wheel) as archive:
        names = set(archive.namelist())
        entry_points = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
        console = archive.read(entry_points).decode()
    assert [f for f in _package_data_files() if f not in names] == []
    extensions = [n for n in names if n.endswith(".so")]
    assert [Path(n).name.split(".")[0] for n in extensions] == ["_fused_step"]  # the one built
    # its C++ sources are in the sdist, not the wheel's business beyond the package data
    assert "toolkit/compiled/fused_step.cpp" in names
    assert "toolkit/py.typed" in names and "toolkit/cli/main.py" in names
    assert not any(
        n.startswith(("tests/", "notebooks/", "planar_priority_toolkit.libs/")) for n in names
    )
    assert "planar-toolkit = toolkit.cli.main:main" in console


@pytest.fixture(scope="module")
def environment(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A fresh virtual environment, empty (no pip), removed afterwards (about 1 GB installed).

    What is installed into it comes in by this environment's pip (``pip --python``): the
    pip that ``python -m venv`` would bundle is this Python's (23.2 for 3.11), which takes
    twice the time of a current one to install the same files.
    """
    where = tmp_path_factory.mktemp("venv")
    created = _run(sys.executable, "-m", "venv", "--without-pip", where)
    assert created.returncode == 0, created.stderr
    assert _run(where / "bin" / "python", "-m", "pip", "--version").returncode != 0  # empty
    yield where
    shutil.rmtree(where, ignore_errors=True)


@pytest.mark.package_index
def test_wheel_installs_from_the_index_and_runs_compiled_outside_the_checkout(
    dists: Dists, environment: Path, tmp_path: Path
) -> None:
    python = environment / "bin" / "python"
    # --no-compile: the .pyc files are written on first import instead (37 s against 76 s here;
    # what is installed, and what runs, is the same)
    pip = (sys.executable, "-m", "pip", "--python", python)
    installed = _run(*pip, "install", "--no-compile", "--only-binary", ":all:", dists.wheel)
    assert installed.returncode == 0, installed.stdout[-3000:] + installed.stderr[-3000:]
    consistent = _run(*pip, "check")  # every requirement of every installed distribution met
    assert consistent.returncode == 0, consistent.stdout + consistent.stderr
    site = Path(
        _run(
            python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"
        ).stdout.strip()
    )
    work = tmp_path / "elsewhere"
    work.mkdir()

    where = _run(
        python, "-c", "import toolkit; print(toolkit.__file__, toolkit.__version__)", cwd=work
    )
    assert where.returncode == 0, where.stderr
    path, version = where.stdout.split()
    assert Path(path).is_relative_to(site)  # the wheel, not the checkout
    assert version == VERSION

    # the fused step is in the wheel, built against the pin the index installs, and taken by
    # a controller
    fused = _run(
        python,
        "-c",
        "from toolkit.compiled import fused; "
        "from toolkit.bench.evaluation import arm_model, build_controller; "
        "c = build_controller(arm_model('arm7'), 'acceleration', 'manipulability'); "
        "print(fused.extension().__file__, repr(c.fused_reason))",
        cwd=work,
    )
    assert fused.returncode == 0, fused.stderr
    assert fused.stderr == ""  # no warning that the Python path runs instead
    library, reason = fused.stdout.split()
    assert Path(library).is_relative_to(site) and reason == "''"

    listed = _run(python, "-m", "toolkit", "list", cwd=work)
    assert listed.returncode == 0, listed.stderr
    # the 18 figures of the thesis and every hyper-redundant scenario of the source tree
    hyper = len(list((ROOT / "toolkit" / "scenarios" / "data" / "hyper").glob("*.toml")))
    assert len(listed.stdout.splitlines()) == 18 + hyper and "fig5_14b" in listed.stdout
    assert "hyper/horn100_priority_vel" in listed.stdout

    script = environment / "bin" / "planar-toolkit"
    console = _run(script, "list", cwd=work)
    assert console.returncode == 0 and console.stdout == listed.stdout
    usage = _run(script, "--help", cwd=work)
    assert usage.returncode == 0 and usage.stdout.startswith("usage: planar-toolkit ")

    outputs = tmp_path / "runs" / "fig5_3"
    ran = _run(python, "-m", "toolkit", "run", "fig5_3", "--out", outputs, "--quiet", cwd=work)
    assert ran.returncode == 0, ran.stderr
    assert "fig5_3: completed" in ran.stdout
    assert "fused control step" not in ran.stderr and "Python path runs" not in ran.stderr
    for name in ("metrics.json", "result.npz", "arm.png", "timeseries.png", "animation.html"):
        assert (outputs / name).stat().st_size > 0
