"""Package discovery that pyproject.toml cannot express on its own.

The data directories ``robots/`` and ``scenes/`` sit at the top of the repository (the
design card) and are shipped as the data packages ``hpp_irrt.robots`` and
``hpp_irrt.scenes`` (mapped in ``[tool.setuptools.package-dir]``).
"""

from setuptools import find_packages, setup

setup(
    packages=[
        *find_packages(include=["hpp_irrt", "hpp_irrt.*"]),
        "hpp_irrt.robots",
        "hpp_irrt.scenes",
    ]
)
