"""MkDocs hooks: the generated API pages (one per public module, docs/gen_pages.py) in the navigation.

The pages are written at build time, so the static ``nav`` of mkdocs.yml cannot list them; without this each
was built but reported as "not included in the nav" and reachable only from the API index.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import docgen  # noqa: E402


def on_config(config, **kwargs):
    pages = [{f"{name}": f"reference/api/{name}.md"} for name in docgen.api_modules()]
    for section in config["nav"]:
        if isinstance(section, dict) and "Reference" in section:
            for i, item in enumerate(section["Reference"]):
                if isinstance(item, dict) and "API" in item:
                    section["Reference"][i] = {"API": ["reference/api/index.md", *pages]}
    return config
