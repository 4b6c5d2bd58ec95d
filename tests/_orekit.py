"""Where the Orekit tests find Orekit's data: $OREKIT_DATA, else the leap-second table in tests/data."""

from __future__ import annotations

import os
from pathlib import Path

DATA = Path(os.environ.get("OREKIT_DATA", Path(__file__).parent / "data" / "orekit-data"))
