"""Package discovery that pyproject.toml cannot express on its own.

The data directories ``robots/`` and ``scenes/`` sit at the top of the repository (the
design card) and are shipped as the data packages ``hpp_irrt.robots`` and
``hpp_irrt.scenes`` (mapped in ``[tool.setuptools.package-dir]``); their subdirectories
are listed as (namespace) packages too, so that setuptools ships them without warning.
"""

from setuptools import find_namespace_packages, find_packages, setup

DATA = ("robots", "scenes")

setup(
    packages=[
        *find_packages(include=["hpp_irrt", "hpp_irrt.*"]),
        *(f"hpp_irrt.{top}" for top in DATA),
        *(
            f"hpp_irrt.{top}.{sub}"
            for top in DATA
            for sub in find_namespace_packages(where=top, exclude=["*__pycache__*"])
        ),
    ]
)
