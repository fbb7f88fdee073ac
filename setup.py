"""pip install . : the extensions qocsim._qocsim and qocsim._render (the drawing functions) built
by CMake (the target qocsim_python builds both, in QOCSIM_BUILD_DIR, default build/ as
scripts/build makes it), packaged with python/qocsim."""
import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent
VERSION = re.search(r"project\(qocsim VERSION ([0-9.]+)",
                    (ROOT / "CMakeLists.txt").read_text()).group(1)


class CMakeBuild(build_ext):
    cmake_done = False  # CMake runs once for both extensions

    def build_extension(self, ext):
        build = pathlib.Path(os.environ.get("QOCSIM_BUILD_DIR", ROOT / "build")).resolve()
        if not CMakeBuild.cmake_done:
            self.cmake(build)
            CMakeBuild.cmake_done = True
        module = ext.name.split(".")[-1]
        built = sorted((build / "python" / "qocsim").glob(f"{module}*.so"))
        if not built:
            sys.exit(f"qocsim: CMake built no {module} module in {build}/python/qocsim "
                     "(python3-dev, python3-numpy and pybind11-dev are needed)")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)
        stubs = build / "python" / "qocsim" / "__init__.pyi"  # generated from the field lists
        if stubs.exists():
            shutil.copyfile(stubs, target.parent / stubs.name)

    @staticmethod
    def cmake(build):
        # The interpreter that runs pip is the one the module is built for (its numpy too); a
        # build directory already configured for it is only built.
        cache = build / "CMakeCache.txt"
        configured = cache.exists() and re.search(
            rf"^_?Python_EXECUTABLE:[A-Z]+={re.escape(sys.executable)}$", cache.read_text(), re.M)
        if not configured:
            subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build),
                            "-DCMAKE_BUILD_TYPE=Release", f"-DPython_EXECUTABLE={sys.executable}"],
                           check=True, stdout=subprocess.DEVNULL)
        subprocess.run(["cmake", "--build", str(build), "-j", str(os.cpu_count() or 1),
                        "--target", "qocsim_python"], check=True)


setup(version=VERSION,
      packages=["qocsim"],
      package_dir={"": "python"},
      package_data={"qocsim": ["py.typed", "*.pyi"]},
      ext_modules=[Extension("qocsim._qocsim", sources=[]),
                   Extension("qocsim._render", sources=[])],
      cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": str(ROOT / "build" / "setuptools")}},
      zip_safe=False)
