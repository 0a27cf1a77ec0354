"""pip install . : the Python package twip (python/twip) with its extension module, built by
CMake (the target _twip of this project). Offline: it needs only Debian's pip, setuptools, wheel,
pybind11, numpy and the project's build dependencies (scripts/setup.sh).

TWIP_BUILD_DIR names a configured CMake build folder to build the module in (e.g. `build`, the
README's build: then nothing is compiled twice); by default build/pip is configured (Release)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = Path(os.environ.get("TWIP_BUILD_DIR") or ROOT / "build" / "pip").resolve()
        if not (build / "CMakeCache.txt").exists():
            gen = ["-G", "Ninja"] if shutil.which("ninja") else []
            subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(build), *gen,
                                   "-DCMAKE_BUILD_TYPE=Release", "-DTWIP_BUILD_TESTS=OFF",
                                   "-DTWIP_BUILD_PYTHON=ON",
                                   f"-DPython3_EXECUTABLE={sys.executable}"])
        subprocess.check_call(["cmake", "--build", str(build), "--target", "_twip",
                               "-j", str(os.cpu_count() or 1)])
        built = sorted((build / "python" / "twip").glob("_twip*.so"))
        if not built:
            raise RuntimeError(f"no _twip module in {build}/python/twip")
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built[0], dest)


# setup.cfg puts setuptools' build and egg-info folders here; egg_info wants it to exist.
(ROOT / "build" / "setuptools").mkdir(parents=True, exist_ok=True)

setup(
    name="twip",
    version="0.1.0",
    description="Model, simulate, analyse and control two-wheeled inverted-pendulum robots",
    packages=["twip"],
    package_dir={"": "python"},
    package_data={"twip": ["*.pyi", "py.typed"]},
    ext_modules=[Extension("twip._twip", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    install_requires=["numpy"],
    python_requires=">=3.11",
)
