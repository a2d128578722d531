"""The compiled control step: the fused C++ step on Pinocchio's and coal's own C++.

Everything else about the package (its metadata, dependencies and data files) is in
pyproject.toml; this file only adds what pyproject.toml cannot express, the include and
library folders of the one extension, ``toolkit.compiled._fused_step`` (``fused_step.cpp``
and the headers of ``toolkit/compiled/fused/``): the whole control step of the
task-priority controller in one call, against numpy's headers, the headers and libraries of
the pin wheel (its cmeel prefix: Pinocchio, boost, coal) and Eigen's from the cmeel-eigen
wheel; all three are build requirements (pyproject.toml), so pip's isolated build has them,
and a build without isolation needs them installed.

It is optional: where it cannot be compiled (no C++ compiler, no Python headers, no pin
wheel with headers) setuptools says so and the install goes on without it; the package then
runs the Python implementation, with one warning (toolkit/compiled/fused.py).
"""

import sys
from pathlib import Path

import numpy
from setuptools import Extension, setup

def cmeel_prefix() -> Path | None:
    """The cmeel prefix that holds Pinocchio's and Eigen's headers, or None."""
    for entry in sys.path:
        for prefix in (Path(entry) / "cmeel.prefix", *Path(entry).parents):
            if prefix.name != "cmeel.prefix":
                continue
            include = prefix / "include"
            if (include / "pinocchio").is_dir() and (include / "eigen3").is_dir():
                return prefix
    return None


def fused_step() -> list[Extension]:
    """The fused step's extension where the headers are found (none otherwise)."""
    prefix = cmeel_prefix()
    if prefix is None:
        print(
            "setup.py: no cmeel prefix with Pinocchio's and Eigen's headers on sys.path "
            "(pip install pin cmeel-eigen); the fused control step is not built",
            file=sys.stderr,
        )
        return []
    include = prefix / "include"
    return [
        Extension(
            "toolkit.compiled._fused_step",
            sources=["toolkit/compiled/fused_step.cpp"],
            depends=sorted(
                str(p) for p in Path("toolkit/compiled/fused").iterdir() if p.suffix in {".h", ".hpp"}
            ),
            include_dirs=[
                numpy.get_include(),
                str(include),
                str(include / "eigen3"),
                str(include / "pinocchio" / "deprecated"),
            ],
            library_dirs=[str(prefix / "lib")],
            libraries=[
                "pinocchio_default",
                "pinocchio_collision",
                "coal",
                f"boost_python{sys.version_info.major}{sys.version_info.minor}",
            ],
            # Pinocchio's own configuration (its CMake exports them), and its prebuilt
            # template instantiations (ABA on Eigen::Ref is linked, not compiled again).
            define_macros=[
                ("BOOST_MPL_LIMIT_LIST_SIZE", "30"),
                ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"),
                ("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None),
                ("BOOST_FUSION_INVOKE_MAX_ARITY", "12"),
                ("PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", None),
                ("PINOCCHIO_WITH_COLLISION", None),
                # coal's (its CMake exports them): the same types as the library's
                ("COAL_BACKWARD_COMPATIBILITY_WITH_HPP_FCL", None),
                ("COAL_HAS_OCTOMAP", None),
                ("COAL_HAVE_OCTOMAP", None),
                ("OCTOMAP_MAJOR_VERSION", "1"),
                ("OCTOMAP_MINOR_VERSION", "10"),
                ("OCTOMAP_PATCH_VERSION", "0"),
                ("NDEBUG", None),
            ],
            # -g0: no debug information (Python's own CFLAGS ask for it: 12 MB against 1 MB)
            extra_compile_args=[
                "-O2",
                "-g0",
                "-std=c++17",
                "-fno-fast-math",
                "-ffp-contract=off",
                "-Wno-deprecated-declarations",
            ],
            language="c++",
            optional=True,
        )
    ]


setup(ext_modules=fused_step())
