"""The CMake build behind `pip install .` (pyproject.toml): setuptools' build_ext configures
flexkane into a build directory of its own, builds the extension flexkane._flexkane and the
generator flexkane-gen, and puts them into the wheel with the shared libraries they use, every
one finding the others beside itself ($ORIGIN). The runtime finds the generator beside its own
library (runtime/src/install_layout.cpp), so on-demand kernels work from the installed package.

Environment: FLEXKANE_WHEEL_BUILD_DIR (the CMake build directory; default build/wheel), JOBS
(parallel jobs), FLEXKANE_CMAKE_ARGS (more -D options, e.g. -DFLEXKANE_WITH_GENERATOR=OFF),
CMAKE_CXX_COMPILER_LAUNCHER (ccache).
"""
import glob
import os
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.path.abspath(os.environ.get("FLEXKANE_WHEEL_BUILD_DIR") or os.path.join(ROOT, "build", "wheel"))
        subprocess.check_call(
            ["cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release", "-DFLEXKANE_BUILD_TESTS=OFF",
             "-DFLEXKANE_BUILD_BENCHMARKS=OFF", "-DFLEXKANE_PYTHON_BUNDLE=ON", "-DCMAKE_BUILD_WITH_INSTALL_RPATH=ON",
             f"-DPython3_EXECUTABLE={sys.executable}", *shlex.split(os.environ.get("FLEXKANE_CMAKE_ARGS", ""))])
        targets = ["flexkane_python"] + (["flexkane-gen"] if self._has_generator(build) else [])
        jobs = os.environ.get("JOBS") or str(os.cpu_count() or 2)
        subprocess.check_call(["cmake", "--build", build, "-j", jobs, "--target", *targets])
        package = os.path.dirname(os.path.abspath(self.get_ext_fullpath(ext.name)))
        os.makedirs(package, exist_ok=True)
        module = glob.glob(os.path.join(build, "python", "flexkane", "_flexkane*.so"))
        if len(module) != 1:
            sys.exit(f"setup.py: expected one _flexkane*.so in {build}/python/flexkane; found {module}")
        shutil.copy2(module[0], self.get_ext_fullpath(ext.name))
        for lib in glob.glob(os.path.join(build, "**", "libflexkane_*.so*"), recursive=True):
            shutil.copy2(lib, package, follow_symlinks=True)
        generator = os.path.join(build, "generator", "flexkane-gen")
        if os.path.exists(generator):
            shutil.copy2(generator, package)

    @staticmethod
    def _has_generator(build):
        with open(os.path.join(build, "CMakeCache.txt"), encoding="utf-8") as f:
            return "FLEXKANE_WITH_GENERATOR:BOOL=ON" in f.read()


setup(ext_modules=[Extension("flexkane._flexkane", sources=[])], cmdclass={"build_ext": CMakeBuild})
