"""The wheel, as a user installs it: every module and data file is in it, and the commands work
from outside the checkout.

The checkout's files are copied to a temporary folder and built into a wheel
there (a build never writes into the checkout), the wheel is installed into a
fresh virtual environment whose only other packages are this environment's
dependencies, and every command runs with ``python -P`` from a folder outside
the checkout, so the current directory cannot shadow the installed copy.
"""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PACKAGES = ("teaming", "analysis")
"""The checkout's top-level packages; every folder below them with an ``__init__.py`` is a subpackage."""
DATA = {"urdf": ("teaming/urdf", "*.urdf"), "experiments": ("teaming/experiments", "*.toml")}
"""Checkout data folder -> (where it installs, the files that must be there)."""

pytestmark = pytest.mark.slow


def checkout_modules() -> set[str]:
    """Every importable module of the checkout's packages, dotted (``teaming.sim.world``)."""
    names = set()
    for top in PACKAGES:
        for path in (REPO / top).rglob("*.py"):
            rel = path.relative_to(REPO).with_suffix("")
            if "__pycache__" in rel.parts or not (path.parent / "__init__.py").is_file():
                continue
            parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
            names.add(".".join(parts))
    return names


def checkout_data_files() -> set[str]:
    """Every data file the package loads at run time, as its path inside the wheel."""
    files = set()
    for folder, (installed, pattern) in DATA.items():
        files |= {f"{installed}/{p.name}" for p in (REPO / folder).glob(pattern)}
    return files


def _source_copy(dest: Path) -> Path:
    """The checkout's files (tracked and untracked-but-not-ignored) copied into ``dest``."""
    listed = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
                            cwd=REPO, capture_output=True, check=True).stdout.decode().split("\0")
    for rel in filter(None, listed):
        source = REPO / rel
        if source.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, dest / rel)
    return dest


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A wheel built from a copy of the checkout."""
    root = tmp_path_factory.mktemp("build")
    source = _source_copy(root / "src")
    out = root / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(out), str(source)],
                   check=True, capture_output=True)
    (found,) = out.glob("teaming-*.whl")
    return found


@pytest.fixture(scope="module")
def venv_python(wheel: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The python of a fresh venv holding only the wheel, with this environment's packages behind it."""
    venv = tmp_path_factory.mktemp("venv") / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet",
                    "--no-deps", "--no-compile", str(wheel)], check=True, capture_output=True)
    own = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                         capture_output=True, text=True, check=True).stdout.strip()
    # The dependencies (pybullet, numpy, ...) come from this environment, after the venv's own
    # site-packages, so the venv's teaming is the one imported.
    Path(own, "zz_dependencies.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    return python


@pytest.fixture(scope="module")
def outside(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A working folder outside the checkout."""
    return tmp_path_factory.mktemp("user")


def _run(python: Path, cwd: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["MPLBACKEND"] = "Agg"
    return subprocess.run([str(python), "-P", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=env)


def test_the_wheel_holds_every_module_of_the_checkout(wheel: Path) -> None:
    with zipfile.ZipFile(wheel) as archive:
        inside = set(archive.namelist())
    modules = {name[:-3].replace("/", ".").removesuffix(".__init__") for name in inside if name.endswith(".py")}
    missing = sorted(checkout_modules() - modules)
    assert not missing, f"modules missing from the wheel: {missing}"


def test_the_wheel_holds_every_data_file(wheel: Path) -> None:
    with zipfile.ZipFile(wheel) as archive:
        inside = set(archive.namelist())
    missing = sorted(checkout_data_files() - inside)
    assert not missing, f"data files missing from the wheel: {missing}"


def test_every_module_imports_from_the_installed_copy(venv_python: Path, outside: Path) -> None:
    script = textwrap.dedent("""
        import importlib, json, sys
        from importlib import resources
        prefix = sys.prefix
        bad = {}
        for name in json.loads(sys.argv[1]):
            try:
                module = importlib.import_module(name)
            except Exception as exc:
                bad[name] = f"{type(exc).__name__}: {exc}"
                continue
            if not str(getattr(module, "__file__", "")).startswith(prefix):
                bad[name] = f"imported from {module.__file__}, not the installed package"
        for name in json.loads(sys.argv[2]):
            package, _, file = name.rpartition("/")
            if not resources.files(package.replace("/", ".")).joinpath(file).is_file():
                bad[name] = "not found by importlib.resources"
        print(json.dumps(bad))
    """)
    done = _run(venv_python, outside, "-c", script, json.dumps(sorted(checkout_modules())),
                json.dumps(sorted(checkout_data_files())))
    assert done.returncode == 0, done.stderr
    bad = json.loads(done.stdout.strip().splitlines()[-1])
    assert not bad, bad


def test_a_gift_wrap_study_and_its_report_run_from_the_installed_package(venv_python: Path, outside: Path) -> None:
    out = outside / "gift"
    done = _run(venv_python, outside, "-m", "teaming.run", "--participants", "1", "--conditions", "fixed,policy",
                "--jobs", "1", "--quiet", "--out", str(out))
    assert done.returncode == 0, done.stderr[-2000:]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "complete"
    assert len((out / "episodes.csv").read_text().strip().splitlines()) == 3  # header + 2 trials
    report = _run(venv_python, outside, "-m", "analysis.report", str(out))
    assert report.returncode == 0, report.stderr[-2000:]
    assert (out / "report.md").is_file()
    assert "Traceback" not in report.stderr


def test_a_teleop_study_runs_from_the_installed_package(venv_python: Path, outside: Path) -> None:
    out = outside / "feed"
    done = _run(venv_python, outside, "-m", "teaming.run", "teleop_feeding", "--participants", "2",
                "--conditions", "blend,policy", "--jobs", "1", "--quiet", "--out", str(out))
    assert done.returncode == 0, done.stderr[-2000:]
    assert len((out / "episodes.csv").read_text().strip().splitlines()) == 5  # header + 4 trials


def test_the_gymnasium_env_steps_from_the_installed_package(venv_python: Path, outside: Path) -> None:
    script = textwrap.dedent("""
        import gymnasium, numpy as np, teaming.envs
        env = gymnasium.make("teaming/GiftWrap-v0")
        obs, info = env.reset(seed=3)
        env.action_space.seed(3)
        for _ in range(5):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        env.close()
        print("stepped", np.isfinite(reward))
    """)
    done = _run(venv_python, outside, "-c", script)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip().endswith("stepped True")
    assert "pybullet build time" not in done.stderr
