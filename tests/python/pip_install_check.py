#!/usr/bin/python3
"""pip install --no-build-isolation . into a fresh prefix, from an existing build directory: the
installed package imports from the prefix, its version is CMake's, and help(qocsim.table) lists
every keyword argument with its unit and default.

  pip_install_check.py SOURCE_DIR BUILD_DIR PREFIX
"""
import os
import pathlib
import shutil
import subprocess
import sys

source, build, prefix = (pathlib.Path(a).resolve() for a in sys.argv[1:4])
shutil.rmtree(prefix, ignore_errors=True)
subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-build-isolation",
                "--no-deps", "--no-cache-dir", "--prefix", str(prefix), str(source)],
               check=True, env={**os.environ, "QOCSIM_BUILD_DIR": str(build)})
packages = sorted(prefix.glob("**/qocsim/__init__.py"))
assert len(packages) == 1, packages
stubs = (packages[0].parent / "__init__.pyi").read_text()
assert "    q_ul: float | str = ...,  # default 0.99" in stubs, stubs[:2000]
assert (packages[0].parent / "py.typed").exists()
check = """
import pydoc, re, sys, qocsim
assert qocsim.__file__.startswith(sys.argv[1]), qocsim.__file__
cmake = re.search(r"project\\(qocsim VERSION ([0-9.]+)", open(sys.argv[2]).read()).group(1)
assert qocsim.__version__.startswith(cmake), (qocsim.__version__, cmake)
text = pydoc.render_doc(qocsim.table, renderer=pydoc.plaintext)
assert "q_ul (float; in [0, 1]): uplink success probability" in text, text
assert "period (str or float [s]): control period tau, whole slots" in text, text
assert text.count("default:") > 40
assert qocsim.tbs(prbs=10, mcs=5)["tbs"] == 1160
"""
subprocess.run([sys.executable, "-c", check, str(prefix), str(source / "CMakeLists.txt")],
               check=True, cwd="/", env={**os.environ, "PYTHONPATH": str(packages[0].parent.parent)})
print(f"pip install: {packages[0].parent}")
