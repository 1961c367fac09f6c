"""Builds the monolss wheel with this project's CMake: pyproject.toml's setuptools back end calls
build_py below, which

1. builds MONOLSS_BUILD_DIR when that names an existing build tree (scripts/test-package reuses
   build/release), else build/wheel (Release, without LibTorch, tests or benchmarks);
2. installs that tree into a staging prefix and takes from it the package, the module and our
   shared libraries (monolss/_libs, with the video module beside them, where the loader looks);
3. points the module at monolss/_libs and each library at its own folder (RPATH $ORIGIN), so the
   wheel needs nothing on LD_LIBRARY_PATH or PYTHONPATH.

The version is CMake's (project(monolss VERSION ...)).
"""
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

ROOT = os.path.dirname(os.path.abspath(__file__))


def cmake_version():
    with open(os.path.join(ROOT, "CMakeLists.txt")) as f:
        return re.search(r"project\(monolss VERSION (\d+\.\d+\.\d+)", f.read()).group(1)


def run(*command):
    print("+", " ".join(command), flush=True)
    subprocess.run(command, check=True)


def needed(library):
    """The DT_NEEDED names of a shared object."""
    return subprocess.run(["patchelf", "--print-needed", library], check=True, capture_output=True,
                          text=True).stdout.split()


class BuildWithCMake(build_py):
    def run(self):
        build_dir = os.environ.get("MONOLSS_BUILD_DIR")
        if build_dir:
            build_dir = os.path.abspath(build_dir)
            if not os.path.isfile(os.path.join(build_dir, "CMakeCache.txt")):
                sys.exit(f"MONOLSS_BUILD_DIR={build_dir}: not a CMake build tree")
        else:
            build_dir = os.path.join(ROOT, "build", "wheel")
            run("cmake", "-S", ROOT, "-B", build_dir, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                "-DMONOLSS_WITH_TORCH=OFF", "-DMONOLSS_BUILD_TESTS=OFF", "-DMONOLSS_BUILD_BENCH=OFF",
                f"-DPython_EXECUTABLE={sys.executable}")
        run("cmake", "--build", build_dir)  # (all of it: cmake --install installs every target)
        package = os.path.join(self.build_lib, "monolss")
        with tempfile.TemporaryDirectory() as stage:
            run("cmake", "--install", build_dir, "--prefix", stage)
            installed = glob.glob(os.path.join(stage, "lib", "python3*", "*-packages", "monolss"))
            if len(installed) != 1:
                sys.exit(f"cmake --install gave {len(installed)} monolss packages under {stage}/lib")
            shutil.rmtree(package, ignore_errors=True)
            shutil.copytree(installed[0], package)
            libs = os.path.join(package, "_libs")
            os.makedirs(libs)
            shutil.copy(os.path.join(stage, "lib", "monolss", "monolss_video.so"), libs)
            # Our libraries that the two modules need, directly or through each other (not training's).
            wanted = glob.glob(os.path.join(package, "_monolss*.so")) + [os.path.join(libs, "monolss_video.so")]
            while wanted:
                for name in needed(wanted.pop()):
                    if name.startswith("libmonolss_") and not os.path.exists(os.path.join(libs, name)):
                        shutil.copy(os.path.join(stage, "lib", name), os.path.join(libs, name))
                        wanted.append(os.path.join(libs, name))
        for library in glob.glob(os.path.join(libs, "*.so*")):
            run("patchelf", "--set-rpath", "$ORIGIN", library)
        for module in glob.glob(os.path.join(package, "_monolss*.so")):
            run("patchelf", "--set-rpath", "$ORIGIN/_libs", module)


class BinaryDistribution(Distribution):
    """A wheel for this platform and Python (it holds compiled code)."""

    def has_ext_modules(self):
        return True


setup(version=cmake_version(), cmdclass={"build_py": BuildWithCMake}, distclass=BinaryDistribution)
