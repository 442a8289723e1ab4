"""The CMake step behind `pip install .` (the metadata is in pyproject.toml).

The extension geotrace._geotrace is built by the project's own CMake, configured for the Python
module alone (no program, tests or benchmarks), and the package folder that python/CMakeLists.txt
lays out, <cmake build>/python/geotrace (the Python files, the extension and whatever else it
copies there), goes into the wheel as it is. The CMake build lives in build-pip/ under the source,
apart from the developer's build/, and is kept, so that installing again rebuilds only what changed.
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

source = pathlib.Path(__file__).resolve().parent
# setuptools' own build/ and geotrace.egg-info/ would land in the source root, build/ among them.
build_base = source / "build-pip"
build_base.mkdir(exist_ok=True)  # egg_info wants its folder to exist


def project_version():
    """The version CMakeLists.txt's project() gives the library, which geotrace.__version__ reports."""
    text = (source / "CMakeLists.txt").read_text()
    match = re.search(r"project\(\s*geotrace\s+VERSION\s+([0-9]+(?:\.[0-9]+)*)", text)
    if not match:
        raise RuntimeError("setup.py: CMakeLists.txt has no project(geotrace VERSION ...)")
    return match.group(1)


class CMakeBuild(build_ext):
    """Builds the CMake target geotrace_python and copies its package folder into the wheel."""

    target = "geotrace_python"  # python/CMakeLists.txt: the extension, and through it the package files

    def build_extension(self, ext):
        if self.inplace or getattr(self, "editable_mode", False):
            raise RuntimeError("geotrace has no editable install: import it from a CMake build "
                               "(PYTHONPATH=build/python) or `pip install .` again after a change")
        cmake_build = pathlib.Path(self.build_temp).resolve() / "cmake"
        # The interpreter running pip is the one the module is built for (cmake/python.cmake
        # would otherwise take /usr/bin/python3).
        subprocess.run(["cmake", "-S", str(source), "-B", str(cmake_build), "-DCMAKE_BUILD_TYPE=Release",
                        "-DGEOTRACE_PYTHON=ON", "-DGEOTRACE_BUILD_CLI=OFF", "-DGEOTRACE_BUILD_TESTS=OFF",
                        "-DGEOTRACE_BUILD_BENCH=OFF", f"-DPython3_EXECUTABLE={sys.executable}"], check=True)
        # Emptied first, so that a file python/CMakeLists.txt no longer copies is not shipped from
        # an earlier build (the objects stay: the module is only linked again).
        package = cmake_build / "python" / "geotrace"
        shutil.rmtree(package, ignore_errors=True)
        package.mkdir(parents=True)
        env = dict(os.environ)
        env.setdefault("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(cmake_build), "--target", self.target], check=True, env=env)

        extension = pathlib.Path(self.get_ext_fullpath(ext.name))
        installed = extension.parent
        shutil.rmtree(installed, ignore_errors=True)
        shutil.copytree(package, installed, ignore=shutil.ignore_patterns("__pycache__"))
        if not extension.is_file():
            raise RuntimeError(f"setup.py: CMake built no {extension.name} in {package} (a module for "
                               f"another interpreter than {sys.executable}?)")


setup(
    version=project_version(),
    # The package comes whole from the CMake build, not from setuptools' discovery of python/.
    packages=[],
    ext_modules=[Extension("geotrace._geotrace", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": str(build_base)}, "egg_info": {"egg_base": str(build_base)}},
)
