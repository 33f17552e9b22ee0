"""Build of the compiled control loop, ``zrm_pin.simulation._simloop`` (everything else is in pyproject.toml).

The package lives under ``src/``, so the tests (run from the checkout) import the installed package, with
its compiled loop.

The extension compiles Pinocchio's header templates (constraint dynamics, RNEA, centroidal momentum)
into one module, so it links no Pinocchio library; the headers come from the build requirements
``libpinocchio`` and ``cmeel-eigen``, found under their ``cmeel.prefix``. It is optional: without a
C++17 compiler the package installs without it and ``zrm_pin.simulation`` runs its Python loop (the
same computation, slower); the simulation tests fail if it is missing, so CI always builds it.
"""

from __future__ import annotations

import sys
from pathlib import Path

from pybind11.setup_helpers import Pybind11Extension
from setuptools import setup


def _cmeel_includes() -> list[str]:
    """Return the include directories of Pinocchio (with Boost) and Eigen from the installed cmeel packages."""
    found: dict[str, str] = {}
    for entry in map(Path, sys.path):
        include = entry / "cmeel.prefix" / "include"
        if "pinocchio" not in found and (include / "pinocchio" / "multibody.hpp").is_file():
            found["pinocchio"] = str(include)
        if "eigen" not in found and (include / "eigen3" / "Eigen" / "Core").is_file():
            found["eigen"] = str(include / "eigen3")
    missing = {"pinocchio", "eigen"} - set(found)
    if missing:
        raise RuntimeError(f"headers of {sorted(missing)} not found: pip install libpinocchio cmeel-eigen")
    return [found["pinocchio"], found["eigen"]]


setup(
    ext_modules=[
        Pybind11Extension(
            "zrm_pin.simulation._simloop",
            ["src/zrm_pin/simulation/_simloop.cpp"],
            include_dirs=_cmeel_includes(),
            # the Boost.MPL limits Pinocchio's joint variant needs (from its CMake target)
            define_macros=[("BOOST_MPL_LIMIT_LIST_SIZE", "30"), ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"),
                           ("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None),
                           ("BOOST_FUSION_INVOKE_MAX_ARITY", "12"), ("NDEBUG", None)],
            cxx_std=17,
            extra_compile_args=["-O3"],
            optional=True,
        )
    ]
)
