"""Orekit for the tests: where its data is, and one way to skip without it or start it once.

Data: ``$OREKIT_DATA``, else the leap-second table in tests/data (all these tests need).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

DATA = Path(os.environ.get("OREKIT_DATA", Path(__file__).parent / "data" / "orekit-data"))
_STARTED = False


def require(module: bool = False) -> None:
    """Skip (the module, with ``module=True``, else the test) without orekit-jpype, a Java runtime or the data;
    otherwise start the JVM, once per process, with the data folder."""
    global _STARTED
    why = None
    try:
        import jpype  # noqa: F401
        import orekit_jpype  # noqa: F401
    except ImportError:
        why = "orekit-jpype is not installed"
    if why is None and shutil.which("java") is None and not os.environ.get("JAVA_HOME"):
        why = "no Java runtime"
    if why is None and not DATA.is_dir():
        why = f"no Orekit data folder ({DATA})"
    if why is not None:
        pytest.skip(why, allow_module_level=module)
    if _STARTED:
        return
    from rigidspin.orekit import start_jvm

    start_jvm()
    from java.io import File
    from org.orekit.data import DataContext, DirectoryCrawler

    DataContext.getDefault().getDataProvidersManager().addProvider(DirectoryCrawler(File(str(DATA))))
    _STARTED = True
