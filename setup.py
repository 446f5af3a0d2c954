"""Packaging beyond what pyproject.toml can say: ``conf/`` and ``prompts/`` stay at the top of the
checkout (the project's layout) and ship inside the package as ``grail.conf`` and ``grail.prompts``,
so ``pip install .``, a built wheel and ``pip install -e .`` all find them (grail/config.py reads
them with importlib.resources). pyproject.toml cannot add mapped packages to a ``find`` result."""

from setuptools import find_namespace_packages, setup

DATA = {"grail.conf": ("conf", "*.yaml"), "grail.prompts": ("prompts", "*.txt")}  # package: (folder, files)


def data_packages() -> dict[str, tuple[str, str]]:
    """Each data package and its sub-folders (a config group each), with the files they ship."""
    found = dict(DATA)
    for package, (folder, pattern) in DATA.items():
        for sub in find_namespace_packages(where=folder, exclude=["*__pycache__*"]):
            found[f"{package}.{sub}"] = (folder + "/" + sub.replace(".", "/"), pattern)
    return found


PACKAGES = data_packages()
setup(
    packages=find_namespace_packages(include=["grail*"], exclude=["*__pycache__*"]) + list(PACKAGES),
    package_dir={package: folder for package, (folder, _) in PACKAGES.items()},
    package_data={"grail": ["sim/models/*.urdf"], **{package: [pattern] for package, (_, pattern) in PACKAGES.items()}},
)
