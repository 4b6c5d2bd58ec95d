"""The papers' example cases, shipped as TOML package data.

``example_names()`` lists them; ``example(name)`` loads one as a
:class:`~rigidspin.case.Case`; ``example_text(name)`` returns its TOML.
Dispersion files for ``rigidspin disperse`` ship beside them as
``<case>.dispersion.toml`` (``dispersion_names()``; ``example_text`` and
``example_path`` take their names too).
"""

from __future__ import annotations

from importlib import resources

from ..case import Case, CaseError, load_case

__all__ = ["example", "example_names", "example_text", "example_path", "dispersion_names"]

_DISPERSION = ".dispersion"


def example_names() -> list[str]:
    """Names of the shipped example cases."""
    return sorted(p.name[:-5] for p in resources.files(__name__).iterdir()
                  if p.name.endswith(".toml") and not p.name[:-5].endswith(_DISPERSION))


def dispersion_names() -> list[str]:
    """Names of the shipped dispersion files (``<case>.dispersion``), for ``rigidspin disperse``."""
    return sorted(p.name[:-5] for p in resources.files(__name__).iterdir()
                  if p.name.endswith(_DISPERSION + ".toml"))


def example_path(name: str):
    """Path of an example's TOML file (raises CaseError for an unknown name)."""
    p = resources.files(__name__).joinpath(f"{name}.toml")
    if not p.is_file():
        raise CaseError(f"example: unknown example {name!r}; available: "
                        f"{', '.join(example_names() + dispersion_names())}")
    return p


def example_text(name: str) -> str:
    """TOML text of an example case."""
    return example_path(name).read_text(encoding="utf-8")


def example(name: str) -> Case:
    """Load a shipped example case by name (e.g. ``"galileo-spinup"``)."""
    if name.endswith(_DISPERSION):
        raise CaseError(f"example: {name!r} is a dispersion file, not a case: give it to rigidspin disperse "
                        "--dispersion (rigidspin examples NAME prints it)")
    with resources.as_file(example_path(name)) as p:
        return load_case(p)
